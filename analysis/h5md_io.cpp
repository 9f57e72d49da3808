// HDF5 access for the analysis (reader of H5MD trajectories, writer of analysis.h5).
#include "analysis/h5md_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analysis/frame_metrics.hpp"
#include "h5/h5.hpp"
#include "sim/error.hpp"

namespace vdwgran::analysis {

namespace {

using h5::Handle;

// As many particles as a scene may hold (particles.count): more would not fit in memory.
constexpr std::size_t kMaxParticles = 100000000;

[[noreturn]] void fail(const std::string& file, const std::string& message) {
  throw InputError(file + ": " + message);
}

[[noreturn]] void damaged(const std::string& file, const std::string& path) {
  fail(file, "cannot read /" + path +
                 ": the file is damaged (HDF5 cannot read its structure there; an intact "
                 "trajectory has it)");
}

// A time axis (step or time) of n samples: an array of n values, or a scalar increment with an
// optional offset attribute (H5MD 1.1 time-dependent data with constant increments).
template <class T>
std::vector<T> read_time_axis(const std::string& file, const Handle& loc, const std::string& path,
                              std::size_t n) {
  const Handle d = h5::try_open(loc, path);
  if (!d.valid()) damaged(file, path);
  if (h5::is_null_dataspace(d)) {
    fail(file, "dataset /" + path + " holds no values (an empty, null dataspace); expected [" +
                   std::to_string(n) + "] (one entry per frame) or a scalar increment");
  }
  const std::vector<hsize_t> dims = h5::dims(d);
  std::vector<T> out(n);
  if (dims.empty()) {
    const std::vector<double> inc = h5::read_dataset<double>(loc, path);
    if (inc.size() != 1) fail(file, "dataset /" + path + " is not a single scalar increment");
    const auto offset = h5::read_attribute_values<double>(d, "offset");
    const double o = offset ? (*offset)[0] : 0.0;
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<T>(o + inc[0] * double(i));
    return out;
  }
  if (dims.size() != 1 || dims[0] != n) {
    fail(file, "dataset " + path + " has shape " + h5::format_dims(dims) + ", expected [" +
                   std::to_string(n) + "] (one entry per frame) or a scalar increment");
  }
  return h5::read_dataset<T>(loc, path);
}

}  // namespace

struct H5mdReader::Handles {
  Handle file;
  std::string position_value;  // path of the position dataset
  bool position_time_series = true;
  std::string box_path;
  std::vector<std::array<double, 3>> box_edges;  // one per position frame
};

H5mdReader::H5mdReader(const std::string& path, const std::string& group)
    : h_(std::make_unique<Handles>()) {
  TrajectoryHeader& hd = header_;
  hd.path = path;
  hd.group = group;
  const h5::Probe kind = h5::probe(path);
  if (kind == h5::Probe::unreadable) fail(path, "cannot open the file (missing or unreadable)");
  if (kind == h5::Probe::not_hdf5)
    fail(path, "is not an HDF5 file (an H5MD trajectory is expected)");
  h_->file = h5::open_file(path, h5::Mode::read);
  const Handle& f = h_->file;
  using h5::is_dataset;
  using h5::is_group;

  if (!is_group(f, "h5md")) fail(path, "is not an H5MD file: no /h5md group");
  {
    const Handle h5md = h5::open_object(f, "h5md");
    const auto version = h5::read_attribute_values<double>(h5md, "version");
    if (!version || version->size() != 2 || (*version)[0] != 1.0) {
      fail(path, "/h5md attribute version must be int[2] {1, x} (H5MD 1.x)");
    }
    if (is_group(f, "h5md/creator")) {
      const Handle creator = h5::open_object(f, "h5md/creator");
      const auto name = h5::read_string_attribute_values(creator, "name");
      const auto ver = h5::read_string_attribute_values(creator, "version");
      hd.creator = (name && !name->empty() ? (*name)[0] : std::string("?")) +
                   (ver && !ver->empty() ? " " + (*ver)[0] : std::string());
    }
  }

  const std::string particles = "particles/" + group;
  if (!is_group(f, particles)) fail(path, "no particle group /" + particles);
  const std::string position = particles + "/position";
  if (is_group(f, position)) {
    h_->position_value = position + "/value";
  } else if (is_dataset(f, position)) {
    h_->position_value = position;  // time-independent positions: one frame
    h_->position_time_series = false;
  } else {
    fail(path, "missing dataset /" + position + "/value (positions)");
  }
  if (!is_dataset(f, h_->position_value)) {
    fail(path, "missing dataset /" + h_->position_value + " (positions)");
  }
  {
    const Handle value = h5::open_dataset(f, h_->position_value);
    std::vector<hsize_t> dims = h5::dims(value);
    if (!h_->position_time_series) dims.insert(dims.begin(), 1);
    if (dims.size() != 3 || dims[2] != 3) {
      fail(path, "dataset /" + h_->position_value + " has shape " + h5::format_dims(dims) +
                     ", expected [frames][N][3]");
    }
    hd.n_frames = dims[0];
    hd.n_particles = dims[1];
    const auto unit = h5::read_string_attribute_values(value, "unit");
    if (unit && !unit->empty()) hd.position_unit = (*unit)[0];
  }
  if (hd.n_frames == 0) fail(path, "dataset /" + h_->position_value + " has no frames");
  if (hd.n_particles == 0) fail(path, "dataset /" + h_->position_value + " has no particles");
  if (hd.n_particles > kMaxParticles) {
    fail(path, "dataset /" + h_->position_value + " declares " + std::to_string(hd.n_particles) +
                   " particles (allowed: at most " + std::to_string(kMaxParticles) + ")");
  }

  if (h_->position_time_series) {
    if (!is_dataset(f, position + "/step")) fail(path, "missing dataset /" + position + "/step");
    hd.steps = read_time_axis<std::int64_t>(path, f, position + "/step", hd.n_frames);
    if (is_dataset(f, position + "/time")) {
      hd.times = read_time_axis<double>(path, f, position + "/time", hd.n_frames);
    }
  } else {
    hd.steps.assign(1, 0);
  }

  // The box: dimension 3, boundary per direction, edges fixed or a time series.
  const std::string box = particles + "/box";
  if (!is_group(f, box)) fail(path, "missing group /" + box);
  {
    const Handle b = h5::open_object(f, box);
    const auto dimension = h5::read_attribute_values<double>(b, "dimension");
    if (!dimension || (*dimension)[0] != 3.0) {
      fail(path, "/" + box + " attribute dimension must be 3");
    }
    const auto boundary = h5::read_string_attribute_values(b, "boundary");
    if (!boundary || boundary->size() != 3) {
      fail(path, "/" + box + " attribute boundary must be 3 strings (\"periodic\" or \"none\")");
    }
    for (int k = 0; k < 3; ++k) {
      std::string s = (*boundary)[k];
      s.erase(s.find_last_not_of(" \t\r\n") + 1);
      if (s != "periodic" && s != "none") {
        fail(path, "/" + box + " boundary[" + std::to_string(k) + "] is \"" + s +
                       "\", allowed: \"periodic\" or \"none\"");
      }
      hd.boundary[k] = s;
      hd.periodic[k] = s == "periodic";
    }
  }
  const std::string edges = box + "/edges";
  auto check_edges = [&](const std::vector<double>& v, std::size_t offset, const std::string& p) {
    std::array<double, 3> e{v[offset], v[offset + 1], v[offset + 2]};
    for (int k = 0; k < 3; ++k) {
      if (!(e[k] > 0.0) || !std::isfinite(e[k])) {
        char value[32];
        std::snprintf(value, sizeof value, "%g", e[k]);
        fail(path,
             "/" + p + " edge " + std::to_string(k) + " is " + value + ", must be finite and > 0");
      }
    }
    return e;
  };
  if (is_dataset(f, edges)) {
    const std::vector<hsize_t> dims = h5::dims(h5::open_dataset(f, edges));
    if (dims.size() != 1 || dims[0] != 3) {
      fail(path, "/" + edges + " has shape " + h5::format_dims(dims) +
                     ", expected [3] (only rectangular boxes are supported)");
    }
    h_->box_edges.assign(hd.n_frames, check_edges(h5::read_dataset<double>(f, edges), 0, edges));
  } else if (is_group(f, edges) && is_dataset(f, edges + "/value")) {
    hd.box_time_dependent = true;
    const std::string value = edges + "/value";
    const std::vector<hsize_t> dims = h5::dims(h5::open_dataset(f, value));
    if (dims.size() != 2 || dims[1] != 3 || dims[0] == 0) {
      fail(path, "/" + value + " has shape " + h5::format_dims(dims) +
                     ", expected [frames][3] (only rectangular boxes are supported)");
    }
    const std::vector<double> all = h5::read_dataset<double>(f, value);
    const std::size_t n_box = dims[0];
    std::vector<std::int64_t> box_steps;
    if (is_dataset(f, edges + "/step")) {
      box_steps = read_time_axis<std::int64_t>(path, f, edges + "/step", n_box);
    }
    h_->box_edges.resize(hd.n_frames);
    for (std::size_t i = 0; i < hd.n_frames; ++i) {
      std::size_t k = i;
      if (!box_steps.empty()) {
        // The box sample with the same step, else the latest one before it.
        auto it = std::upper_bound(box_steps.begin(), box_steps.end(), hd.steps[i]);
        if (it == box_steps.begin()) {
          fail(path,
               "/" + edges + " has no sample at or before step " + std::to_string(hd.steps[i]));
        }
        k = static_cast<std::size_t>(it - box_steps.begin()) - 1;
      } else if (n_box != hd.n_frames) {
        fail(path, "/" + value + " has " + std::to_string(n_box) + " samples and no step, but " +
                       "there are " + std::to_string(hd.n_frames) + " position frames");
      }
      h_->box_edges[i] = check_edges(all, 3 * k, value);
    }
  } else {
    fail(path, "missing dataset /" + edges + " (box edge lengths)");
  }

  if (is_group(f, "parameters")) {
    const Handle p = h5::open_object(f, "parameters");
    const auto hash = h5::read_string_attribute_values(p, "scene_hash");
    if (hash && !hash->empty()) hd.scene_hash = (*hash)[0];
  }
  if (is_group(f, "parameters/derived")) {
    const Handle p = h5::open_object(f, "parameters/derived");
    const auto names = h5::attribute_names(p);
    if (!names) damaged(path, "parameters/derived (its attributes)");
    for (const std::string& name : *names) {
      const auto v = h5::read_attribute_values<double>(p, name);
      if (v && v->size() == 1) hd.derived[name] = (*v)[0];
    }
    if (hd.derived.count("diameter")) hd.diameter_m = hd.derived["diameter"];
  }
}

H5mdReader::~H5mdReader() = default;

std::vector<double> H5mdReader::positions(std::size_t frame) const {
  const TrajectoryHeader& hd = header_;
  const Handle d = h5::try_open(h_->file, h_->position_value);
  if (!d.valid()) damaged(hd.path, h_->position_value);
  // A frame declared but never written reads as zeros, which would pass for particles piled
  // at the origin.
  if (!h5::row_stored(d, h_->position_time_series ? frame : 0)) {
    fail(hd.path, "frame " + std::to_string(frame) + " of /" + h_->position_value +
                      " was declared but never written (no data stored: the writer stopped "
                      "or the dataset was extended); choose other --frames");
  }
  try {
    return h_->position_time_series ? h5::read_row<double>(d, frame) : h5::read_all<double>(d);
  } catch (const h5::ReadError&) {
    fail(hd.path, "cannot read frame " + std::to_string(frame) + " of /" + h_->position_value);
  }
}

std::array<double, 3> H5mdReader::edges(std::size_t frame) const { return h_->box_edges[frame]; }

// ---------------------------------------------------------------------------------------------
// analysis.h5

namespace {

// The numbers of analysis.h5 in the native types, its strings variable-length UTF-8.
void attribute(const Handle& obj, const std::string& name, double value) {
  h5::write_attribute(obj, name, value);
}

void attribute(const Handle& obj, const std::string& name, int value) {
  h5::write_attribute(obj, name, value);
}

void attribute(const Handle& obj, const std::string& name, const std::string& value) {
  h5::write_attribute(obj, name, value, h5::StringType::variable);
}

// rows of equal length as a [rows][cols] dataset.
void write_rows(const Handle& loc, const std::string& name,
                const std::vector<std::vector<double>>& rows) {
  const std::size_t cols = rows.empty() ? 0 : rows[0].size();
  std::vector<double> flat;
  flat.reserve(rows.size() * cols);
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  h5::write_dataset(loc, name, flat, {rows.size(), cols});
}

template <class F>
std::vector<double> per_frame(const AnalysisReport& r, F get) {
  std::vector<double> v;
  for (const FrameRecord& f : r.frames) v.push_back(static_cast<double>(get(f)));
  return v;
}

void write_thresholds(const Handle& g, const AnalysisOptions& o) {
  const PhaseThresholds& t = o.phase;
  attribute(g, "rc_d", o.rc_d);
  attribute(g, "solid_rc_d", o.solid_rc_d);
  attribute(g, "nucleus_size", o.nucleus_size);
  attribute(g, "local_radius_d", t.local_radius_d);
  attribute(g, "dense_local_phi", t.dense_local_phi);
  attribute(g, "profile_bin_d", t.profile_bin_d);
  attribute(g, "plug_fraction", t.plug_fraction);
  attribute(g, "density_contrast", t.density_contrast);
  attribute(g, "cluster_fraction", t.cluster_fraction);
  attribute(g, "pc_crystalline_fraction", t.pc_crystalline_fraction);
  attribute(g, "liquid_local_phi", t.liquid_local_phi);
  attribute(g, "solid_bond_threshold", t.solid_bond_threshold);
  attribute(g, "min_solid_bonds", t.min_solid_bonds);
}

}  // namespace

bool is_analysis_file(const std::string& path) {
  if (h5::probe(path) != h5::Probe::hdf5) return false;
  const Handle file = h5::try_open_file(path, h5::Mode::read);
  if (!file.valid()) return false;
  const auto creator = h5::read_string_attribute_values(file, "creator");
  return creator && creator->size() == 1 && (*creator)[0] == "vdwgran analyze";
}

void write_analysis_h5(const std::string& path, const AnalysisReport& r) {
  Handle file = h5::create_file(path);
  const Handle& f = file;
  attribute(f, "schema", kSchemaVersion);
  attribute(f, "creator", std::string("vdwgran analyze"));
  attribute(f, "input", r.input_path);
  attribute(f, "scene_hash", r.scene_hash.value_or(""));
  attribute(f, "phase", r.phase);
  attribute(f, "diameter_m", r.diameter_m);
  attribute(f, "diameter_source", r.diameter_source);
  attribute(f, "N", static_cast<int>(r.n_particles));
  attribute(f, "lengths", std::string("in units of the particle diameter d"));
  {
    const Handle g = h5::create_group(f, "thresholds");
    write_thresholds(g, r.options);
  }

  const std::size_t nf = r.frames.size();
  {
    const Handle g = h5::create_group(f, "frames");
    std::vector<std::int64_t> index, step;
    std::vector<double> time;
    std::vector<std::string> phase, reason;
    for (const FrameRecord& fr : r.frames) {
      index.push_back(static_cast<std::int64_t>(fr.index));
      step.push_back(fr.step);
      time.push_back(fr.time.value_or(std::nan("")));
      phase.push_back(fr.phase.label);
      reason.push_back(fr.phase.reason);
    }
    h5::write_dataset(g, "index", index);
    h5::write_dataset(g, "step", step);
    h5::write_dataset(g, "time", time);
    h5::write_dataset(g, "phase", phase);
    h5::write_dataset(g, "phase_reason", reason);
    for (const FrameMetric& m : frame_metrics()) h5::write_dataset(g, m.name, per_frame(r, m.of));

    const Handle h = h5::create_group(g, "histograms");
    attribute(h, "contents",
              std::string("counts per frame; q bins on [0,1], Z bins 0..z_max, "
                          "x_profile filling fraction per x bin"));
    auto rows = [&](auto get) {
      std::vector<std::vector<double>> out;
      for (const FrameRecord& fr : r.frames) out.push_back(get(fr.histograms));
      return out;
    };
    if (nf > 0) {
      write_rows(h, "q6", rows([](auto& x) { return x.q6; }));
      write_rows(h, "q6_dense", rows([](auto& x) { return x.q6_dense; }));
      write_rows(h, "q4", rows([](auto& x) { return x.q4; }));
      write_rows(h, "q4_dense", rows([](auto& x) { return x.q4_dense; }));
      write_rows(h, "z", rows([](auto& x) { return x.z; }));
      write_rows(h, "z_dense", rows([](auto& x) { return x.z_dense; }));
      write_rows(h, "z_crystalline", rows([](auto& x) { return x.z_crystalline; }));
      write_rows(h, "x_profile", rows([](auto& x) { return x.x_profile; }));
    }
  }
  {
    const Handle g = h5::create_group(f, "average");
    attribute(g, "contents",
              std::string("averages over the analysed frames first..last (count of them); "
                          "histograms as probability densities"));
    attribute(g, "first", static_cast<int>(r.average_first));
    attribute(g, "last", static_cast<int>(r.average_last));
    attribute(g, "count", static_cast<int>(r.average_count));
    h5::write_dataset(g, "q_edges", bin_edges(r.options.q_bins, 0.0, 1.0));
    h5::write_dataset(g, "q6", r.q6);
    h5::write_dataset(g, "q6_dense", r.q6_dense);
    h5::write_dataset(g, "q4", r.q4);
    h5::write_dataset(g, "q4_dense", r.q4_dense);
    std::vector<int> z_values;
    for (int z = 0; z <= r.options.z_max; ++z) z_values.push_back(z);
    h5::write_dataset(g, "z_values", z_values);
    h5::write_dataset(g, "z", r.z);
    h5::write_dataset(g, "z_dense", r.z_dense);
    h5::write_dataset(g, "z_crystalline", r.z_crystalline);
    h5::write_dataset(g, "x_bin_centres_d", r.x_bin_centres_d);
    h5::write_dataset(g, "x_profile", r.x_profile);
    h5::write_dataset(g, "x_profile_centred", r.x_profile_centred);
    std::vector<double> peaks;
    for (const Peak& p : r.q6_peaks_dense) peaks.push_back(p.position);
    h5::write_dataset(g, "q6_peaks_dense", peaks);
    for (const FrameMetric& m : frame_metrics())
      if (m.average_attribute) attribute(g, m.name, r.mean.at(m.name));
  }
  {
    const Handle g = h5::create_group(f, "nucleation");
    attribute(g, "size", r.options.nucleus_size);
    attribute(g, "frame", r.nucleation_frame ? static_cast<int>(*r.nucleation_frame) : -1);
    attribute(g, "step",
              r.nucleation_step ? static_cast<double>(*r.nucleation_step) : std::nan(""));
    attribute(g, "time", r.nucleation_time.value_or(std::nan("")));
    attribute(g, "growth_rate_per_s", r.growth_rate_per_s.value_or(std::nan("")));
    attribute(g, "growth_frames", static_cast<int>(r.growth_frames));
    attribute(g, "rule",
              std::string("the first analysed frame whose largest solid cluster holds >= size "
                          "particles; frame -1 (step, time NaN) if none does"));
  }
  {
    const Handle g = h5::create_group(f, "rdf");
    attribute(g, "normalisation", r.rdf.normalisation);
    attribute(g, "volume_d3", r.rdf.volume);
    attribute(g, "slab_thickness_d", r.rdf.slab_thickness);
    attribute(g, "dr_d", r.options.rdf_dr_d);
    attribute(g, "r_max_d", r.rdf_r_max_used);
    h5::write_dataset(g, "r_lo", r.rdf.r_lo);
    h5::write_dataset(g, "r", r.rdf.r_mid);
    h5::write_dataset(g, "g", r.rdf.g);
    h5::write_dataset(g, "edge_fraction", r.rdf.edge_fraction);
    h5::write_dataset(g, "cumulative_pairs", r.rdf.cumulative_pairs);
  }
  if (nf > 0) {
    const Handle g = h5::create_group(f, "last_frame");
    const FrameRecord& last = r.frames.back();
    attribute(g, "index", static_cast<int>(last.index));
    attribute(g, "step", static_cast<double>(last.step));
    const FrameAnalysis& a = r.last_frame;
    h5::write_dataset(g, "q6", a.q6);
    h5::write_dataset(g, "q4", a.q4);
    h5::write_dataset(g, "z", a.z);
    h5::write_dataset(g, "solid_bonds", a.solid_bonds);
    h5::write_dataset(g, "crystalline", a.crystalline);
    {
      const Handle d = h5::write_dataset(g, "structure", a.structure);
      attribute(d, "legend", std::string(kStructureLegend));
      attribute(d, "method",
                std::string("adaptive common-neighbour analysis "
                            "(Stukowski 2012)"));
    }
    h5::write_dataset(g, "dense", a.dense);
    h5::write_dataset(g, "local_phi", a.local_phi);
    h5::write_dataset(g, "cluster_label", a.cluster_label);
    h5::write_dataset(g, "solid_cluster_label", a.solid_cluster_label);
    h5::write_dataset(g, "dense_cluster_label", a.dense_cluster_label);
  }
  h5::flush(file);
  h5::close_file(file);
}

}  // namespace vdwgran::analysis
