#include "export/export.hpp"

#include <filesystem>
#include <fstream>
#include <optional>

#include "analysis/analyze.hpp"
#include "export/text_formats.hpp"
#include "export/trajectory_input.hpp"
#include "export/xdmf_format.hpp"
#include "sim/error.hpp"
#include "sim/files.hpp"

namespace vdwgran::exporting {
namespace {

namespace fs = std::filesystem;

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string format_of(const ExportRequest& q) {
  std::string from_name;
  for (const char* ext : {".xyz", ".extxyz"})
    if (ends_with(q.output, ext)) from_name = "xyz";
  for (const char* ext : {".lammpstrj", ".dump", ".lammps"})
    if (ends_with(q.output, ext)) from_name = "lammps";
  for (const char* ext : {".xdmf", ".xmf"})
    if (ends_with(q.output, ext)) from_name = "xdmf";
  if (q.format.empty()) return from_name.empty() ? "xyz" : from_name;
  if (q.format != "xyz" && q.format != "lammps" && q.format != "xdmf")
    throw InputError("--format = '" + q.format +
                     "' is not allowed: one of xyz (extended XYZ: ASE, OVITO), "
                     "lammps (LAMMPS dump: OVITO, VMD, MDAnalysis), "
                     "xdmf (XDMF sidecar pointing into traj.h5: ParaView)");
  if (!from_name.empty() && from_name != q.format)
    throw InputError("--format = '" + q.format + "' but the output " + q.output +
                     " has the extension of " + from_name +
                     ": give a matching name, or leave --format out");
  return q.format;
}

LengthUnit unit_of(const std::string& name, double diameter) {
  if (name == "d" || name.empty()) return {"d", diameter};
  if (name == "m") return {"m", 1.0};
  if (name == "um") return {"um", 1e-6};
  throw InputError("--length-unit = '" + name +
                   "' is not allowed: one of d (particle diameters), m, um");
}

}  // namespace

ExportResult run_export(const ExportRequest& q) {
  ExportResult r;
  r.format = format_of(q);
  if (q.stride < 1) throw InputError("--stride = 0 is not allowed: it must be >= 1");
  if (q.no_analysis && !q.analysis.empty())
    throw InputError("--analysis = '" + q.analysis +
                     "' and --no-analysis are both given: give one of the two");

  std::string traj = q.input;
  if (fs::is_directory(traj)) traj = (fs::path(traj) / "traj.h5").string();
  if (!fs::exists(traj))
    throw InputError("input " + q.input +
                     ": no such file (TRAJ.h5 or a run directory holding traj.h5)");
  const fs::path beside = fs::path(traj).parent_path();

  // Bad options are refused before anything is read or written.
  const TrajectoryInput input(traj);
  const TrajectoryInfo& t = input.info();
  const LengthUnit unit = unit_of(q.length_unit, t.diameter);
  if (r.format == "xdmf" && !q.length_unit.empty() && q.length_unit != "m")
    throw InputError("--length-unit = '" + q.length_unit +
                     "' is not allowed with --format xdmf: the sidecar points at traj.h5's own "
                     "data, in m (give m, or leave --length-unit out)");
  if (r.format == "xdmf" && q.time_item)
    throw InputError("--time-item is not allowed with --format xdmf: it is for lammps");
  const analysis::FrameRange range =
      analysis::parse_frame_range(q.frames.empty() ? "0:" : q.frames, t.n_frames);

  r.output = q.output.empty() ? (beside / (r.format == "xyz"    ? "traj.xyz"
                                           : r.format == "xdmf" ? "traj.xdmf"
                                                                : "traj.lammpstrj"))
                                    .string()
                              : q.output;
  if (fs::exists(r.output) && !q.force)
    throw InputError("output " + r.output +
                     " exists: give --force to overwrite it (nothing was written)");
  if (fs::is_directory(r.output))
    throw InputError("output " + r.output + " is a directory: give a file name");

  std::optional<ParticleColumns> columns;
  if (!q.no_analysis) {
    if (!q.analysis.empty()) {
      if (!fs::exists(q.analysis))
        throw InputError("--analysis = '" + q.analysis + "': no such file");
      columns = read_particle_columns(q.analysis, t);
      r.analysis = q.analysis;
    } else if (const fs::path a = beside / "analysis.h5"; fs::exists(a)) {
      try {
        columns = read_particle_columns(a.string(), t);
        r.analysis = a.string();
      } catch (const InputError& e) {
        r.note = std::string("not using ") + a.string() + ": " + e.what();
      }
    }
  }
  if (columns) r.analysed_frame = columns->frame;

  const std::string tmp = r.output + ".tmp";
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError("output " + r.output + ": cannot create " + tmp +
                       " (check the directory is writable)");
    r.first = range.first;
    if (r.format == "xdmf") {
      // The sidecar names the HDF5 files by paths relative to itself (OUTPUT.tmp is in the
      // same directory as OUTPUT).
      const fs::path dir = fs::absolute(fs::path(r.output)).parent_path();
      const auto relative_name = [&dir](const std::string& file) {
        return fs::absolute(file)
            .lexically_normal()
            .lexically_relative(dir.lexically_normal())
            .generic_string();
      };
      XdmfSources src;
      src.traj_file = traj, src.traj_ref = relative_name(traj);
      if (columns) {
        src.analysis_file = r.analysis, src.analysis_ref = relative_name(r.analysis);
        src.analysed_frame = columns->frame;
      }
      std::vector<std::size_t> frames;
      for (std::size_t i = range.first; i <= range.last; i += q.stride) frames.push_back(i);
      write_xdmf(out, t, frames, src);
      r.frames = frames.size(), r.last = frames.back();
    }
    for (std::size_t i = range.first; r.format != "xdmf" && i <= range.last; i += q.stride) {
      const Frame f = input.frame(i);
      const ParticleColumns* c = columns ? &*columns : nullptr;
      if (r.format == "xyz")
        write_extxyz_frame(out, t, f, c, unit);
      else
        write_lammps_frame(out, t, f, c, unit, q.time_item);
      r.last = i;
      ++r.frames;
    }
    out.flush();
    if (!out) throw InputError("output " + r.output + ": writing " + tmp + " failed (disk full?)");
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);  // never a half file, under either name
    throw;
  }
  rename_durably(tmp, r.output);
  return r;
}

}  // namespace vdwgran::exporting
