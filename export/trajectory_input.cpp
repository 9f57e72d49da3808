#include "export/trajectory_input.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "sim/error.hpp"

namespace vdwgran::exporting {
namespace {

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw InputError(file + ": " + what);
}

bool exists(hid_t loc, const std::string& path) {
  std::string prefix;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    prefix = path.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
  return true;
}

std::vector<hsize_t> dims_of(hid_t dataset) {
  hid_t space = H5Dget_space(dataset);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(std::size_t(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  return dims;
}

// A whole numeric dataset, converted to T by HDF5.
template <class T>
std::vector<T> read_all(const std::string& file, hid_t loc, const std::string& path, hid_t mem_type,
                        std::vector<hsize_t>* dims = nullptr) {
  if (!exists(loc, path)) fail(file, "has no dataset /" + path);
  hid_t ds = H5Dopen2(loc, path.c_str(), H5P_DEFAULT);
  if (ds < 0) fail(file, "cannot open /" + path);
  const std::vector<hsize_t> d = dims_of(ds);
  hsize_t n = 1;
  for (hsize_t k : d) n *= k;
  std::vector<T> out(n);
  const herr_t status =
      n > 0 ? H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) : 0;
  H5Dclose(ds);
  if (status < 0) fail(file, "cannot read /" + path + " as numbers");
  if (dims) *dims = d;
  return out;
}

std::optional<double> number_attribute(hid_t loc, const std::string& object, const char* name) {
  if (!exists(loc, object) || H5Aexists_by_name(loc, object.c_str(), name, H5P_DEFAULT) <= 0)
    return std::nullopt;
  hid_t a = H5Aopen_by_name(loc, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  hid_t space = H5Aget_space(a);
  const bool one = H5Sget_simple_extent_npoints(space) == 1;
  double v = 0;
  const bool ok = one && H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0;
  H5Sclose(space), H5Aclose(a);
  return ok ? std::optional<double>(v) : std::nullopt;
}

// The strings of an attribute, fixed- or variable-length, scalar or array.
std::vector<std::string> string_attribute(hid_t loc, const std::string& object, const char* name) {
  std::vector<std::string> out;
  if (!exists(loc, object) || H5Aexists_by_name(loc, object.c_str(), name, H5P_DEFAULT) <= 0)
    return out;
  hid_t a = H5Aopen_by_name(loc, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT);
  hid_t type = H5Aget_type(a), space = H5Aget_space(a);
  const std::size_t n = std::size_t(H5Sget_simple_extent_npoints(space));
  if (H5Tget_class(type) == H5T_STRING) {
    hid_t mem = H5Tcopy(H5T_C_S1);
    if (H5Tis_variable_str(type) > 0) {
      H5Tset_size(mem, H5T_VARIABLE);
      std::vector<char*> raw(n, nullptr);
      if (H5Aread(a, mem, raw.data()) >= 0)
        for (char* s : raw) out.emplace_back(s ? s : "");
      H5Dvlen_reclaim(mem, space, H5P_DEFAULT, raw.data());
    } else {
      const std::size_t size = H5Tget_size(type) + 1;
      H5Tset_size(mem, size);
      std::vector<char> raw(n * size, '\0');
      if (H5Aread(a, mem, raw.data()) >= 0)
        for (std::size_t k = 0; k < n; ++k)
          out.emplace_back(raw.data() + k * size, strnlen(raw.data() + k * size, size));
    }
    H5Tclose(mem);
  }
  H5Tclose(type), H5Sclose(space), H5Aclose(a);
  return out;
}

}  // namespace

struct TrajectoryInput::Handles {
  hid_t file = -1;
  ~Handles() {
    if (file >= 0) H5Fclose(file);
  }
};

TrajectoryInput::TrajectoryInput(const std::string& path) : h_(std::make_unique<Handles>()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  TrajectoryInfo& t = info_;
  t.path = path;
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) fail(path, "cannot be opened (missing or unreadable)");
  if (is_hdf5 == 0) fail(path, "is not an HDF5 file (a vdwgran traj.h5 is expected)");
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl, 0, 1);
#endif
  h_->file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (h_->file < 0) fail(path, "cannot be opened as HDF5");
  const hid_t f = h_->file;
  if (!exists(f, "h5md")) fail(path, "is not an H5MD file (no /h5md)");

  const std::vector<double> edges =
      read_all<double>(path, f, "particles/all/box/edges", H5T_NATIVE_DOUBLE);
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
    hid_t ds = H5Dopen2(f, value.c_str(), H5P_DEFAULT);
    const std::vector<hsize_t> d = dims_of(ds);
    H5Dclose(ds);
    if (d.size() != 3 || d[2] != 3) fail(path, "/" + value + " is not [frames][N][3]");
    if (std::string(name) == "position")
      t.n_frames = d[0], t.n_particles = d[1];
    else if (d[0] != t.n_frames || d[1] != t.n_particles)
      fail(path, "/" + value + " has another shape than the positions");
  }
  if (t.n_frames == 0) fail(path, "has no frames");
  t.steps = read_all<std::int64_t>(path, f, "particles/all/position/step", H5T_NATIVE_INT64);
  t.times = read_all<double>(path, f, "particles/all/position/time", H5T_NATIVE_DOUBLE);
  if (t.steps.size() != t.n_frames || t.times.size() != t.n_frames)
    fail(path, "/particles/all/position step or time has not one entry per frame");

  const std::string derived = "parameters/derived";
  if (auto d = number_attribute(f, derived, "diameter"))
    t.diameter = *d;
  else if (exists(f, "particles/all/diameter"))
    t.diameter = read_all<double>(path, f, "particles/all/diameter", H5T_NATIVE_DOUBLE).at(0);
  else
    fail(path,
         "has no particle diameter (/parameters/derived@diameter or /particles/all/diameter)");
  const std::vector<std::string> hash = string_attribute(f, "parameters", "scene_hash");
  if (!hash.empty()) t.scene_hash = hash[0];

  // The walls at each frame: the series written with the frames; in older files the thermo
  // rows of the bottom wall at the frames' steps; else the drive without its schedule.
  walls_.resize(t.n_frames);
  if (exists(f, "observables/wall_position/value")) {
    const std::vector<double> v =
        read_all<double>(path, f, "observables/wall_position/value", H5T_NATIVE_DOUBLE);
    const auto s =
        read_all<std::int64_t>(path, f, "observables/wall_position/step", H5T_NATIVE_INT64);
    if (s != t.steps || v.size() != 2 * t.n_frames)
      fail(path, "/observables/wall_position is not at the frames' steps");
    for (std::size_t i = 0; i < t.n_frames; ++i) walls_[i] = {v[2 * i], v[2 * i + 1]};
    t.walls_source = "/observables/wall_position";
    return;
  }
  std::map<std::int64_t, double> thermo;
  if (exists(f, "observables/wall_z/value")) {
    const auto v = read_all<double>(path, f, "observables/wall_z/value", H5T_NATIVE_DOUBLE);
    const auto s = read_all<std::int64_t>(path, f, "observables/wall_z/step", H5T_NATIVE_INT64);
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
    out.resize(t.n_particles * 3);
    hid_t ds = H5Dopen2(h_->file, value.c_str(), H5P_DEFAULT);
    hid_t space = H5Dget_space(ds);
    const hsize_t start[3] = {index, 0, 0}, count[3] = {1, t.n_particles, 3};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    hid_t mem = H5Screate_simple(3, count, nullptr);
    const herr_t status = H5Dread(ds, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, out.data());
    H5Sclose(mem), H5Sclose(space), H5Dclose(ds);
    if (status < 0) fail(t.path, "cannot read frame " + std::to_string(index) + " of /" + value);
  }
  return fr;
}

ParticleColumns read_particle_columns(const std::string& path, const TrajectoryInfo& trajectory) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0)
    fail(path, "is not a readable HDF5 file (an analysis.h5 is expected)");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) fail(path, "cannot be opened as HDF5");
  ParticleColumns c;
  try {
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
    c.q6 = read_all<double>(path, f, "last_frame/q6", H5T_NATIVE_DOUBLE);
    c.coordination = read_all<int>(path, f, "last_frame/z", H5T_NATIVE_INT);
    c.crystalline = read_all<int>(path, f, "last_frame/crystalline", H5T_NATIVE_INT);
    c.cluster_label = read_all<int>(path, f, "last_frame/cluster_label", H5T_NATIVE_INT);
    for (const auto* v : {&c.coordination, &c.crystalline, &c.cluster_label})
      if (v->size() != trajectory.n_particles || c.q6.size() != trajectory.n_particles)
        fail(path, "/last_frame arrays do not have one entry per particle");
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  H5Fclose(f);
  return c;
}

}  // namespace vdwgran::exporting

namespace vdwgran::exporting {

std::optional<DatasetShape> dataset_shape(const std::string& file, const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(file.c_str()) <= 0) return std::nullopt;
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl, 0, 1);
#endif
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (f < 0) return std::nullopt;
  std::optional<DatasetShape> out;
  const std::string rel = path.empty() || path[0] != '/' ? path : path.substr(1);
  if (exists(f, rel)) {
    hid_t ds = H5Dopen2(f, rel.c_str(), H5P_DEFAULT);
    if (ds >= 0) {
      hid_t type = H5Dget_type(ds);
      const H5T_class_t cls = H5Tget_class(type);
      const std::size_t size = H5Tget_size(type);
      DatasetShape s;
      for (hsize_t d : dims_of(ds)) s.dims.push_back(std::size_t(d));
      s.precision = size;
      if (cls == H5T_FLOAT) {
        s.number_type = "Float";
      } else if (cls == H5T_INTEGER) {
        const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
        s.number_type = size == 1 ? (is_signed ? "Char" : "UChar") : (is_signed ? "Int" : "UInt");
      }
      if (!s.number_type.empty()) out = s;
      H5Tclose(type);
      H5Dclose(ds);
    }
  }
  H5Fclose(f);
  return out;
}

}  // namespace vdwgran::exporting
