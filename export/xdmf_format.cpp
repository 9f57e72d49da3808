#include "export/xdmf_format.hpp"

#include <cstdio>
#include <optional>

#include "sim/error.hpp"

namespace vdwgran::exporting {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string dims_text(const std::vector<std::size_t>& dims) {
  std::string s;
  for (std::size_t d : dims) s += (s.empty() ? "" : " ") + std::to_string(d);
  return s;
}

// A dataset the sidecar names, checked to be there with the expected dimensions.
struct Ref {
  std::string text;  // FILE:/path
  DatasetShape shape;
};

Ref reference(const std::string& file, const std::string& ref, const std::string& path,
              const std::vector<std::size_t>& dims) {
  const std::optional<DatasetShape> s = dataset_shape(file, path);
  if (!s)
    throw InputError(file + ": has no numeric dataset " + path + " (the XDMF sidecar names it)");
  if (s->dims != dims)
    throw InputError(file + ": " + path + " is [" + dims_text(s->dims) + "], [" + dims_text(dims) +
                     "] expected");
  return {xml_escape(ref) + ":" + path, *s};
}

std::string data_item(const Ref& r, const std::string& indent) {
  return indent + "<DataItem Format=\"HDF\" NumberType=\"" + r.shape.number_type +
         "\" Precision=\"" + std::to_string(r.shape.precision) + "\" Dimensions=\"" +
         dims_text(r.shape.dims) + "\">" + r.text + "</DataItem>\n";
}

// Frame i of a [F][N][3] dataset: start (i 0 0), stride (1 1 1), count (1 N 3).
std::string frame_slab(const Ref& r, std::size_t i, std::size_t n, const std::string& indent) {
  return indent + "<DataItem ItemType=\"HyperSlab\" Dimensions=\"" + std::to_string(n) +
         " 3\" Type=\"HyperSlab\">\n" + indent + "  <DataItem Dimensions=\"3 3\" Format=\"XML\">" +
         std::to_string(i) + " 0 0 1 1 1 1 " + std::to_string(n) + " 3</DataItem>\n" +
         data_item(r, indent + "  ") + indent + "</DataItem>\n";
}

}  // namespace

void write_xdmf(std::ostream& out, const TrajectoryInfo& t, const std::vector<std::size_t>& frames,
                const XdmfSources& src) {
  const std::size_t n = t.n_particles, nf = t.n_frames;
  const Ref pos =
      reference(src.traj_file, src.traj_ref, "/particles/all/position/value", {nf, n, 3});
  const Ref vel =
      reference(src.traj_file, src.traj_ref, "/particles/all/velocity/value", {nf, n, 3});
  const Ref diam = reference(src.traj_file, src.traj_ref, "/particles/all/diameter", {n});
  struct Column {
    const char* name;
    const char* path;
    Ref ref;
  };
  std::vector<Column> columns;
  if (!src.analysis_file.empty())
    for (const auto& [name, path] : {std::pair{"q6", "/last_frame/q6"},
                                     {"coordination", "/last_frame/z"},
                                     {"crystalline", "/last_frame/crystalline"},
                                     {"cluster", "/last_frame/cluster_label"}})
      columns.push_back({name, path, reference(src.analysis_file, src.analysis_ref, path, {n})});

  out << "<?xml version=\"1.0\" ?>\n"
         "<!-- vdwgran export, format xdmf: the frames of a trajectory as points for "
         "ParaView (no data copied: every array is read from the HDF5 file named, relative to "
         "this file). Lengths in m, velocities in m/s, time in s. -->\n"
         "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
         "  <Domain>\n"
         "    <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t i : frames) {
    const std::string in = "          ";
    out << "      <Grid Name=\"frame " << i << " step " << t.steps[i]
        << "\" GridType=\"Uniform\">\n"
        << "        <Time Value=\"" << num(t.times[i]) << "\"/>\n"
        << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\"/>\n"
        << "        <Geometry GeometryType=\"XYZ\">\n"
        << frame_slab(pos, i, n, in) << "        </Geometry>\n"
        << "        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << frame_slab(vel, i, n, in) << "        </Attribute>\n"
        << "        <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << in << "<DataItem ItemType=\"Function\" Function=\"$0 / 2\" Dimensions=\"" << n << "\">\n"
        << data_item(diam, in + "  ") << in << "</DataItem>\n"
        << "        </Attribute>\n";
    if (i == src.analysed_frame)
      for (const Column& c : columns)
        out << "        <Attribute Name=\"" << c.name
            << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            << data_item(c.ref, in) << "        </Attribute>\n";
    out << "      </Grid>\n";
  }
  out << "    </Grid>\n  </Domain>\n</Xdmf>\n";
}

}  // namespace vdwgran::exporting
