#include "export/trajectory_input.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "h5/h5.hpp"
#include "sim/error.hpp"

namespace vdwgran::exporting {
namespace {

using h5::Handle;

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw InputError(file + ": " + what);
}

// A numeric attribute of one value of the object at `object`; nullopt when either is absent.
std::optional<double> number_attribute(const Handle& loc, const std::string& object,
                                       const char* name) {
  if (!h5::exists(loc, object)) return std::nullopt;
  return h5::read_attribute<double>(h5::open_object(loc, object), name);
}

// The strings of an attribute of the object at `object`, fixed- or variable-length, scalar or
// array; empty when either is absent.
std::vector<std::string> string_attribute(const Handle& loc, const std::string& object,
                                          const char* name) {
  if (!h5::exists(loc, object)) return {};
  return h5::read_string_attribute_values(h5::open_object(loc, object), name)
      .value_or(std::vector<std::string>{});
}

}  // namespace

struct TrajectoryInput::Handles {
  Handle file;
};

TrajectoryInput::TrajectoryInput(const std::string& path) : h_(std::make_unique<Handles>()) {
  TrajectoryInfo& t = info_;
  t.path = path;
  const h5::Probe kind = h5::probe(path);
  if (kind == h5::Probe::unreadable) fail(path, "cannot be opened (missing or unreadable)");
  if (kind == h5::Probe::not_hdf5)
    fail(path, "is not an HDF5 file (a vdwgran traj.h5 is expected)");
  h_->file = h5::open_file(path, h5::Mode::read);
  const Handle& f = h_->file;
  using h5::exists;
  if (!exists(f, "h5md")) fail(path, "is not an H5MD file (no /h5md)");

  const std::vector<double> edges = h5::read_dataset<double>(f, "particles/all/box/edges");
  if (edges.size() != 3)
    fail(path, "/particles/all/box/edges is not [3] (a fixed rectangular box)");
  for (int k = 0; k < 3; ++k) t.box[k] = edges[k];
  const std::vector<std::string> boundary = string_attribute(f, "particles/all/box", "boundary");
  if (boundary.size() != 3) fail(path, "/particles/all/box has no boundary attribute of 3 strings");
  for (int k = 0; k < 3; ++k) t.periodic[k] = boundary[k].rfind("periodic", 0) == 0;

  for (const char* name : {"position", "velocity"}) {
    const std::string value = std::string("particles/all/") + name + "/value";
    if (!exists(f, value))
      fail(path, "has no /" + value + " (export needs positions and velocities)");
    const std::vector<hsize_t> d = h5::dims(h5::open_dataset(f, value));
    if (d.size() != 3 || d[2] != 3) fail(path, "/" + value + " is not [frames][N][3]");
    if (std::string(name) == "position")
      t.n_frames = d[0], t.n_particles = d[1];
    else if (d[0] != t.n_frames || d[1] != t.n_particles)
      fail(path, "/" + value + " has another shape than the positions");
  }
  if (t.n_frames == 0) fail(path, "has no frames");
  t.steps = h5::read_dataset<std::int64_t>(f, "particles/all/position/step");
  t.times = h5::read_dataset<double>(f, "particles/all/position/time");
  if (t.steps.size() != t.n_frames || t.times.size() != t.n_frames)
    fail(path, "/particles/all/position step or time has not one entry per frame");

  const std::string derived = "parameters/derived";
  if (auto d = number_attribute(f, derived, "diameter"))
    t.diameter = *d;
  else if (exists(f, "particles/all/diameter"))
    t.diameter = h5::read_dataset<double>(f, "particles/all/diameter").at(0);
  else
    fail(path,
         "has no particle diameter (/parameters/derived@diameter or /particles/all/diameter)");
  const std::vector<std::string> hash = string_attribute(f, "parameters", "scene_hash");
  if (!hash.empty()) t.scene_hash = hash[0];

  // The walls at each frame: the series written with the frames; in older files the thermo
  // rows of the bottom wall at the frames' steps; else the drive without its schedule.
  walls_.resize(t.n_frames);
  if (exists(f, "observables/wall_position/value")) {
    const std::vector<double> v = h5::read_dataset<double>(f, "observables/wall_position/value");
    const auto s = h5::read_dataset<std::int64_t>(f, "observables/wall_position/step");
    if (s != t.steps || v.size() != 2 * t.n_frames)
      fail(path, "/observables/wall_position is not at the frames' steps");
    for (std::size_t i = 0; i < t.n_frames; ++i) walls_[i] = {v[2 * i], v[2 * i + 1]};
    t.walls_source = "/observables/wall_position";
    return;
  }
  std::map<std::int64_t, double> thermo;
  if (exists(f, "observables/wall_z/value")) {
    const auto v = h5::read_dataset<double>(f, "observables/wall_z/value");
    const auto s = h5::read_dataset<std::int64_t>(f, "observables/wall_z/step");
    for (std::size_t k = 0; k < std::min(v.size(), s.size()); ++k) thermo[s[k]] = v[k];
  }
  const auto amplitude = number_attribute(f, derived, "amplitude_d");
  const auto frequency = number_attribute(f, derived, "frequency");
  bool computed = false;
  for (std::size_t i = 0; i < t.n_frames; ++i) {
    double bottom = 0;
    if (auto it = thermo.find(t.steps[i]); it != thermo.end())
      bottom = it->second;
    else if (amplitude && frequency) {
      bottom = *amplitude * t.diameter * std::sin(2 * M_PI * *frequency * t.times[i]);
      computed = true;
    } else {
      fail(path, "has no wall position at step " + std::to_string(t.steps[i]) +
                     " (no /observables/wall_position, no wall_z row, no drive parameters)");
    }
    walls_[i] = {bottom, bottom + t.box[2]};
  }
  t.walls_source =
      computed ? "drive.amplitude_d and frequency (an older file; a drive.schedule is not followed)"
               : "/observables/wall_z";
}

TrajectoryInput::~TrajectoryInput() = default;

Frame TrajectoryInput::frame(std::size_t index) const {
  const TrajectoryInfo& t = info_;
  if (index >= t.n_frames) fail(t.path, "has no frame " + std::to_string(index));
  Frame fr;
  fr.index = index, fr.step = t.steps[index], fr.time = t.times[index];
  fr.wall_bottom = walls_[index][0], fr.wall_top = walls_[index][1];
  for (const char* name : {"position", "velocity"}) {
    const std::string value = std::string("particles/all/") + name + "/value";
    std::vector<double>& out = std::string(name) == "position" ? fr.position : fr.velocity;
    try {
      out = h5::read_row<double>(h5::open_dataset(h_->file, value), index);
    } catch (const h5::ReadError&) {
      fail(t.path, "cannot read frame " + std::to_string(index) + " of /" + value);
    }
  }
  return fr;
}

ParticleColumns read_particle_columns(const std::string& path, const TrajectoryInfo& trajectory) {
  if (h5::probe(path) != h5::Probe::hdf5)
    fail(path, "is not a readable HDF5 file (an analysis.h5 is expected)");
  const Handle f = h5::open_file(path, h5::Mode::read);
  using h5::exists;
  ParticleColumns c;
  {
    if (!exists(f, "last_frame"))
      fail(path, "has no /last_frame (not an analysis.h5 of vdwgran analyze)");
    const auto n = number_attribute(f, ".", "N");
    if (n && std::size_t(*n) != trajectory.n_particles)
      fail(path, "analyses N = " + std::to_string(long(*n)) + " particles, but " + trajectory.path +
                     " has " + std::to_string(trajectory.n_particles));
    const std::vector<std::string> hash = string_attribute(f, ".", "scene_hash");
    if (!hash.empty() && !hash[0].empty() && !trajectory.scene_hash.empty() &&
        hash[0] != trajectory.scene_hash)
      fail(path, "is the analysis of scene " + hash[0] + ", but " + trajectory.path +
                     " holds scene " + trajectory.scene_hash);
    const auto index = number_attribute(f, "last_frame", "index");
    const auto step = number_attribute(f, "last_frame", "step");
    if (!index || !step) fail(path, "/last_frame has no index or step attribute");
    c.frame = std::size_t(*index), c.step = std::int64_t(*step);
    if (c.frame >= trajectory.n_frames || trajectory.steps[c.frame] != c.step)
      fail(path, "/last_frame is frame " + std::to_string(c.frame) + " at step " +
                     std::to_string(c.step) + ", which " + trajectory.path + " does not have");
    c.q6 = h5::read_dataset<double>(f, "last_frame/q6");
    c.coordination = h5::read_dataset<int>(f, "last_frame/z");
    c.crystalline = h5::read_dataset<int>(f, "last_frame/crystalline");
    c.cluster_label = h5::read_dataset<int>(f, "last_frame/cluster_label");
    for (const auto* v : {&c.coordination, &c.crystalline, &c.cluster_label})
      if (v->size() != trajectory.n_particles || c.q6.size() != trajectory.n_particles)
        fail(path, "/last_frame arrays do not have one entry per particle");
  }
  return c;
}

}  // namespace vdwgran::exporting

namespace vdwgran::exporting {

std::optional<DatasetShape> dataset_shape(const std::string& file, const std::string& path) {
  if (h5::probe(file) != h5::Probe::hdf5) return std::nullopt;
  const Handle f = h5::try_open_file(file, h5::Mode::read);
  if (!f.valid()) return std::nullopt;
  const std::string rel = path.empty() || path[0] != '/' ? path : path.substr(1);
  const Handle ds = h5::try_open(f, rel);
  if (!ds.valid()) return std::nullopt;
  const h5::ElementType type = h5::element_type(ds);
  DatasetShape s;
  for (hsize_t d : h5::dims(ds)) s.dims.push_back(std::size_t(d));
  s.precision = type.size;
  if (type.type_class == h5::ElementType::floating) {
    s.number_type = "Float";
  } else if (type.type_class == h5::ElementType::integer) {
    s.number_type =
        type.size == 1 ? (type.is_signed ? "Char" : "UChar") : (type.is_signed ? "Int" : "UInt");
  }
  if (s.number_type.empty()) return std::nullopt;
  return s;
}

}  // namespace vdwgran::exporting
