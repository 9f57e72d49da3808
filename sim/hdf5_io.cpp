#include "sim/hdf5_io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "sim/error.hpp"
#include "sim/files.hpp"
#include "sim/hash.hpp"
#include "sim/provenance.hpp"

namespace vdwgran {
namespace {

// Why the last HDF5 call failed: the system's reason where HDF5's error stack has one (a full
// disk: "No space left on device"), else the innermost description.
std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto& out = *static_cast<std::string*>(data);
        const std::string desc = e->desc != nullptr ? e->desc : "";
        const auto at = desc.find("error message = '");
        if (at != std::string::npos) {
          const auto from = at + 17;
          out = desc.substr(from, desc.find('\'', from) - from);
          return 1;  // the system's reason: stop here
        }
        if (out.empty()) out = desc;
        return 0;
      },
      &reason);
  return reason.empty() ? "HDF5 error" : reason;
}

// Writes fail for reasons outside the program (a full disk, a read-only mount): exit 2 with the
// reason, never an internal error.
void check(herr_t status, const char* what) {
  if (status < 0) throw OutputError(std::string("HDF5: writing ") + what + " failed: " + hdf5_reason());
}
hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw OutputError(std::string("HDF5: writing ") + what + " failed: " + hdf5_reason());
  return id;
}

// File access without HDF5's file locks: they fail on some cluster file systems (Lustre, NFS)
// and a run directory has one writer anyway.
hid_t file_access() {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl, 0, 1);
#endif
  return fapl;
}
hid_t create_file(const std::string& path) {
  hid_t fapl = file_access();
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  return f;
}
// A trajectory: HDF5 file format version 2 (superblock 2, the 1.8 object formats), which H5MD
// recommends (it tracks the creation and modification times of each object); any HDF5 1.8
// or later reads it.
hid_t create_trajectory_file(const std::string& path) {
  hid_t fapl = file_access();
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  return f;
}
hid_t open_file(const std::string& path, unsigned mode) {
  hid_t fapl = file_access();
  hid_t f = H5Fopen(path.c_str(), mode, fapl);
  H5Pclose(fapl);
  return f;
}

void write_string_attribute(hid_t obj, const char* name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, value.empty() ? "" : value.data()), name);
  H5Aclose(attr), H5Sclose(space), H5Tclose(type);
}

void write_string_array_attribute(hid_t obj, const char* name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const auto& v : values) width = std::max(width, v.size());
  std::vector<char> buf(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) values[k].copy(&buf[k * width], values[k].size());
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, width);
  H5Tset_strpad(type, H5T_STR_NULLPAD);
  hsize_t dims = values.size();
  hid_t space = H5Screate_simple(1, &dims, nullptr);
  hid_t attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, buf.data()), name);
  H5Aclose(attr), H5Sclose(space), H5Tclose(type);
}

template <class T>
void write_scalar_attribute(hid_t obj, const char* name, hid_t type, T value) {
  if (H5Aexists(obj, name) > 0) H5Adelete(obj, name);
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, &value), name);
  H5Aclose(attr), H5Sclose(space);
}

template <class T>
bool read_scalar_attribute(hid_t obj, const char* name, hid_t type, T& value) {
  if (H5Aexists(obj, name) <= 0) return false;
  hid_t attr = H5Aopen(obj, name, H5P_DEFAULT);
  if (attr < 0) return false;
  hid_t space = H5Aget_space(attr);
  const bool scalar = H5Sget_simple_extent_npoints(space) == 1;
  H5Sclose(space);
  const bool ok = scalar && H5Aread(attr, type, &value) >= 0;
  H5Aclose(attr);
  return ok;
}

void write_string_dataset(hid_t loc, const char* name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t ds = checked(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value.empty() ? "" : value.data()), name);
  H5Dclose(ds), H5Sclose(space), H5Tclose(type);
}

// A fixed-length string dataset (as written above), or nullopt-like false.
bool read_string_dataset(hid_t loc, const char* name, std::string& out) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return false;
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0) return false;
  hid_t type = H5Dget_type(ds);
  bool ok = H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type);
  if (ok) {
    std::vector<char> buf(H5Tget_size(type) + 1, '\0');
    ok = H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0;
    out.assign(buf.data(), std::find(buf.begin(), buf.end() - 1, '\0') - buf.begin());
  }
  H5Tclose(type), H5Dclose(ds);
  return ok;
}

// An H5MD time series: a group with extensible datasets step [F], time [F], value [F, inner...].
class Series {
 public:
  Series() = default;
  static Series create(hid_t parent, const std::string& name, std::vector<hsize_t> inner, hid_t value_type,
                       const char* unit) {
    Series s(std::move(inner), value_type);
    s.group_ = checked(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name.c_str());
    s.step_ = make(s.group_, "step", {}, H5T_NATIVE_INT64, 4096);
    s.time_ = make(s.group_, "time", {}, H5T_NATIVE_DOUBLE, 4096);
    hsize_t per_frame = 1;
    for (hsize_t d : s.inner_) per_frame *= d;
    s.value_ = make(s.group_, "value", s.inner_, value_type, per_frame > 1 ? 1 : 4096);
    if (unit) write_string_attribute(s.value_, "unit", unit);
    write_string_attribute(s.time_, "unit", "s");
    return s;
  }
  // An existing series of a file opened for writing; false when it is not there.
  static bool open(hid_t parent, const std::string& name, std::vector<hsize_t> inner, hid_t value_type, Series& out) {
    if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) return false;
    Series s(std::move(inner), value_type);
    s.group_ = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
    if (s.group_ < 0) return false;
    s.step_ = H5Dopen2(s.group_, "step", H5P_DEFAULT);
    s.time_ = H5Dopen2(s.group_, "time", H5P_DEFAULT);
    s.value_ = H5Dopen2(s.group_, "value", H5P_DEFAULT);
    if (s.step_ < 0 || s.time_ < 0 || s.value_ < 0) {
      s.close();
      return false;
    }
    s.frames_ = std::min({extent(s.step_), extent(s.time_), extent(s.value_)});
    out = s;
    return true;
  }
  void append(long step, double time, const void* value) {
    std::int64_t st = step;
    append_one(step_, {}, H5T_NATIVE_INT64, &st);
    append_one(time_, {}, H5T_NATIVE_DOUBLE, &time);
    append_one(value_, inner_, value_type_, value);
    ++frames_;
  }
  // Keeps the rows whose step is <= `step` (the steps increase along a series).
  void truncate_after(long step) {
    std::vector<std::int64_t> steps(static_cast<std::size_t>(frames_));
    if (frames_ > 0) check(H5Dread(step_, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps.data()), "read steps");
    long keep = 0;
    while (keep < frames_ && steps[std::size_t(keep)] <= step) ++keep;
    for (hid_t ds : {step_, time_, value_}) {
      hid_t sp = H5Dget_space(ds);
      std::vector<hsize_t> dims(std::size_t(std::max(1, H5Sget_simple_extent_ndims(sp))));
      H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
      H5Sclose(sp);
      dims[0] = hsize_t(keep);
      check(H5Dset_extent(ds, dims.data()), "truncate series");
    }
    frames_ = keep;
  }
  void close() {
    for (hid_t* h : {&step_, &time_, &value_})
      if (*h >= 0) H5Dclose(*h), *h = -1;
    if (group_ >= 0) H5Gclose(group_), group_ = -1;
  }

 private:
  Series(std::vector<hsize_t> inner, hid_t value_type) : inner_(std::move(inner)), value_type_(value_type) {}
  static long extent(hid_t ds) {
    hid_t sp = H5Dget_space(ds);
    hsize_t dims[8] = {0};
    const int nd = H5Sget_simple_extent_ndims(sp);
    if (nd > 0 && nd <= 8) H5Sget_simple_extent_dims(sp, dims, nullptr);
    H5Sclose(sp);
    return long(dims[0]);
  }
  static hid_t make(hid_t g, const char* name, const std::vector<hsize_t>& inner, hid_t type, hsize_t chunk_frames) {
    std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{chunk_frames};
    for (hsize_t d : inner) dims.push_back(d), max.push_back(d), chunk.push_back(d);
    hid_t space = H5Screate_simple(int(dims.size()), dims.data(), max.data());
    hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(plist, int(chunk.size()), chunk.data());
    hid_t ds = checked(H5Dcreate2(g, name, type, space, H5P_DEFAULT, plist, H5P_DEFAULT), name);
    H5Pclose(plist), H5Sclose(space);
    return ds;
  }
  void append_one(hid_t ds, const std::vector<hsize_t>& inner, hid_t type, const void* data) {
    std::vector<hsize_t> dims{hsize_t(frames_ + 1)}, start{hsize_t(frames_)}, count{1};
    for (hsize_t d : inner) dims.push_back(d), start.push_back(0), count.push_back(d);
    check(H5Dset_extent(ds, dims.data()), "extend dataset");
    hid_t file_space = H5Dget_space(ds);
    H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    hid_t mem_space = H5Screate_simple(int(count.size()), count.data(), nullptr);
    check(H5Dwrite(ds, type, mem_space, file_space, H5P_DEFAULT, data), "write frame");
    H5Sclose(mem_space), H5Sclose(file_space);
  }

  std::vector<hsize_t> inner_;
  hid_t value_type_ = -1;
  hid_t group_ = -1, step_ = -1, time_ = -1, value_ = -1;
  long frames_ = 0;
};

struct Observable {
  const char* name;
  const char* unit;
  bool integer;
};
// The rows of /observables, in the order of Thermo.
const Observable kObservables[] = {
    {"kinetic_energy", "J", false},   {"contact_energy", "J", false},    {"vdw_energy", "J", false},
    {"gravity_energy", "J", false},   {"wall_work", "J", false},         {"dissipated_energy", "J", false},
    {"energy_balance_residual", "J", false}, {"contacts", nullptr, true}, {"collisions", nullptr, true},
    {"wall_collisions", nullptr, true}, {"wall_z", "m", false},          {"amplitude_d", nullptr, false},
    {"max_overlap_d", nullptr, false},
};

// The bottom and top wall at every frame, [frames][2] (/observables/wall_z is the bottom wall at
// the thermo rows).
const char* const kWallPosition = "wall_position";

// A time-independent element: one value per particle, [N].
void write_per_particle(hid_t group, const char* name, const std::vector<double>& values, const char* unit) {
  hsize_t n = values.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t ds = checked(H5Dcreate2(group, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
  if (n > 0) check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), name);
  write_string_attribute(ds, "unit", unit);
  H5Dclose(ds), H5Sclose(space);
}

// Silences HDF5's error printing (errors are turned into exceptions with a message here).
// And no clean-up at exit: HDF5 1.10 crashes there (H5F__close_cb) when a file failed to close
// (a full disk), turning exit status 2 into a segfault. Every file here is closed explicitly
// before it is renamed, so the clean-up has nothing to do. It must precede HDF5's start-up.
void quiet_hdf5() {
  static const bool no_exit_cleanup = [] { return H5dont_atexit() >= 0; }();
  (void)no_exit_cleanup;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

}  // namespace

struct TrajectoryWriter::Impl {
  std::string path, part;
  std::size_t n = 0;
  hid_t file = -1;
  Series position, velocity;
  std::map<std::string, Series> observables;
  Series walls;            // the walls at each frame (absent in files written before it)
  bool has_walls = false;
  std::vector<double> buffer;

  // Opens every series of `file` (after create or reopen); false when one is missing.
  bool open_series() {
    hid_t all = H5Gopen2(file, "particles/all", H5P_DEFAULT);
    if (all < 0) return false;
    bool ok = Series::open(all, "position", {hsize_t(n), 3}, H5T_NATIVE_DOUBLE, position) &&
              Series::open(all, "velocity", {hsize_t(n), 3}, H5T_NATIVE_DOUBLE, velocity);
    H5Gclose(all);
    hid_t obs = H5Gopen2(file, "observables", H5P_DEFAULT);
    if (obs < 0) return false;
    for (const auto& o : kObservables) {
      Series s;
      ok = ok && Series::open(obs, o.name, {}, o.integer ? H5T_NATIVE_UINT64 : H5T_NATIVE_DOUBLE, s);
      observables[o.name] = s;
    }
    has_walls = Series::open(obs, kWallPosition, {2}, H5T_NATIVE_DOUBLE, walls);
    H5Gclose(obs);
    return ok;
  }
  void close_all() {
    position.close(), velocity.close(), walls.close();
    for (auto& [k, s] : observables) s.close();
    if (file >= 0 && H5Fclose(file) < 0) {
      file = -1;
      throw OutputError("cannot write " + part + " (closing it failed: " + hdf5_reason() + ")");
    }
    file = -1;
  }
  void mark(long step, bool complete) {
    hid_t params = checked(H5Gopen2(file, "parameters", H5P_DEFAULT), "open /parameters");
    write_scalar_attribute(params, "last_step", H5T_NATIVE_INT64, std::int64_t(step));
    write_scalar_attribute(params, "complete", H5T_NATIVE_INT, int(complete));
    H5Gclose(params);
  }
};

TrajectoryWriter::TrajectoryWriter() : impl_(new Impl) {}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryHeader& h) : impl_(new Impl) {
  Impl& m = *impl_;
  m.path = path;
  m.part = path + ".part";
  m.n = h.n_particles;
  quiet_hdf5();
  std::remove(m.part.c_str());
  m.file = create_trajectory_file(m.part);
  if (m.file < 0) throw OutputError("cannot create " + m.part + ": " + hdf5_reason());

  hid_t h5md = H5Gcreate2(m.file, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  {
    int version[2] = {1, 1};
    hsize_t two = 2;
    hid_t space = H5Screate_simple(1, &two, nullptr);
    hid_t attr = H5Acreate2(h5md, "version", H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, H5T_NATIVE_INT, version);
    H5Aclose(attr), H5Sclose(space);
    // H5MD: the author is the person who ran the program, the creator the program.
    hid_t author = H5Gcreate2(h5md, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_string_attribute(author, "name", h.author_name);
    if (!h.author_email.empty()) write_string_attribute(author, "email", h.author_email);
    H5Gclose(author);
    hid_t creator = H5Gcreate2(h5md, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_string_attribute(creator, "name", "vdwgran");
    write_string_attribute(creator, "version", build_version());
    H5Gclose(creator);
    // The units module 1.0: every dimensionful dataset carries a unit string in SI symbols.
    hid_t modules = H5Gcreate2(h5md, "modules", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t units = H5Gcreate2(modules, "units", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    int units_version[2] = {1, 0};
    hid_t units_space = H5Screate_simple(1, &two, nullptr);
    hid_t units_attr = H5Acreate2(units, "version", H5T_NATIVE_INT, units_space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(units_attr, H5T_NATIVE_INT, units_version);
    H5Aclose(units_attr), H5Sclose(units_space);
    write_string_attribute(units, "system", "SI");
    H5Gclose(units), H5Gclose(modules);
  }
  H5Gclose(h5md);

  hid_t particles = H5Gcreate2(m.file, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  hid_t all = H5Gcreate2(particles, "all", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  hid_t box = H5Gcreate2(all, "box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  write_scalar_attribute(box, "dimension", H5T_NATIVE_INT, 3);
  write_string_array_attribute(box, "boundary", {"periodic", "periodic", "none"});
  {
    hsize_t three = 3;
    hid_t space = H5Screate_simple(1, &three, nullptr);
    hid_t ds = H5Dcreate2(box, "edges", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, h.box);
    write_string_attribute(ds, "unit", "m");
    H5Dclose(ds), H5Sclose(space);
  }
  H5Gclose(box);
  m.position = Series::create(all, "position", {hsize_t(m.n), 3}, H5T_NATIVE_DOUBLE, "m");
  m.velocity = Series::create(all, "velocity", {hsize_t(m.n), 3}, H5T_NATIVE_DOUBLE, "m s-1");
  // Time-independent per-particle elements (every particle alike).
  write_per_particle(all, "diameter", std::vector<double>(m.n, h.diameter), "m");
  write_per_particle(all, "mass", std::vector<double>(m.n, h.mass), "kg");
  H5Gclose(all), H5Gclose(particles);

  hid_t obs = H5Gcreate2(m.file, "observables", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const auto& o : kObservables)
    m.observables[o.name] = Series::create(obs, o.name, {}, o.integer ? H5T_NATIVE_UINT64 : H5T_NATIVE_DOUBLE, o.unit);
  m.walls = Series::create(obs, kWallPosition, {2}, H5T_NATIVE_DOUBLE, "m");
  m.has_walls = true;
  H5Gclose(obs);

  hid_t params = H5Gcreate2(m.file, "parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  write_string_dataset(params, "scene", h.scene_toml);
  if (h.scene_toml.size() < 60000) write_string_attribute(params, "scene", h.scene_toml);
  write_string_attribute(params, "scene_hash", h.scene_hash);
  hid_t derived = H5Gcreate2(params, "derived", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const auto& [name, value] : h.derived) write_scalar_attribute(derived, name.c_str(), H5T_NATIVE_DOUBLE, value);
  H5Gclose(derived);
  hid_t prov = H5Gcreate2(params, "provenance", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const auto& [name, value] : h.provenance) write_string_attribute(prov, name.c_str(), value);
  H5Gclose(prov), H5Gclose(params);
  m.mark(-1, false);
  H5Fflush(m.file, H5F_SCOPE_GLOBAL);
}

std::unique_ptr<TrajectoryWriter> TrajectoryWriter::resume(const std::string& path, long step) {
  quiet_hdf5();
  if (!std::filesystem::exists(path))
    throw InputError("--resume: the trajectory " + path + " is missing, so the frames before the checkpoint "
                     "are lost; the run cannot be continued (start it again in a new directory)");
  const auto [last, complete] = trajectory_progress(path);
  if (last < step)
    throw InputError("--resume: the trajectory " + path + " holds rows up to step " + std::to_string(last) +
                     " only, but the checkpoint is at step " + std::to_string(step) +
                     "; it is not the trajectory of this checkpoint");
  (void)complete;
  std::unique_ptr<TrajectoryWriter> w(new TrajectoryWriter());
  Impl& m = *w->impl_;
  m.path = path;
  m.part = path + ".part";
  copy_file_atomic(path, m.part);
  m.file = open_file(m.part, H5F_ACC_RDWR);
  if (m.file < 0) throw InputError("--resume: " + path + " cannot be opened as HDF5");
  {  // N from the position frames
    hid_t ds = H5Dopen2(m.file, "particles/all/position/value", H5P_DEFAULT);
    if (ds < 0) throw InputError("--resume: " + path + " has no /particles/all/position/value");
    hid_t sp = H5Dget_space(ds);
    hsize_t dims[3] = {0, 0, 0};
    const int nd = H5Sget_simple_extent_ndims(sp);
    if (nd == 3) H5Sget_simple_extent_dims(sp, dims, nullptr);
    H5Sclose(sp), H5Dclose(ds);
    if (nd != 3 || dims[2] != 3) throw InputError("--resume: " + path + ": position/value is not [frames, N, 3]");
    m.n = std::size_t(dims[1]);
  }
  if (!m.open_series()) throw InputError("--resume: " + path + " lacks a series vdwgran writes: not its trajectory");
  m.position.truncate_after(step), m.velocity.truncate_after(step);
  if (m.has_walls) m.walls.truncate_after(step);
  for (auto& [k, s] : m.observables) s.truncate_after(step);
  m.mark(step, false);
  H5Fflush(m.file, H5F_SCOPE_GLOBAL);
  return w;
}

TrajectoryWriter::~TrajectoryWriter() {
  if (impl_ && impl_->file >= 0) {
    try {
      impl_->close_all();
    } catch (...) {
    }
  }
}

void TrajectoryWriter::append_frame(const State& s, double time, double wall_bottom, double wall_top) {
  Impl& m = *impl_;
  m.buffer.resize(3 * m.n);
  // Rows in particle-id order, whatever the storage order.
  for (std::size_t i = 0; i < m.n; ++i) {
    double* row = &m.buffer[3 * std::size_t(s.id[i])];
    row[0] = s.x[i], row[1] = s.y[i], row[2] = s.z[i];
  }
  m.position.append(s.step, time, m.buffer.data());
  for (std::size_t i = 0; i < m.n; ++i) {
    double* row = &m.buffer[3 * std::size_t(s.id[i])];
    row[0] = s.vx[i], row[1] = s.vy[i], row[2] = s.vz[i];
  }
  m.velocity.append(s.step, time, m.buffer.data());
  const double walls[2] = {wall_bottom, wall_top};
  if (m.has_walls) m.walls.append(s.step, time, walls);
}

void TrajectoryWriter::append_observables(const Thermo& t) {
  const double reals[] = {t.kinetic_energy, t.contact_energy, t.vdw_energy, t.gravity_energy,
                          t.wall_work, t.dissipated_energy, t.balance_residual};
  const std::uint64_t counts[] = {t.contacts, t.collisions, t.wall_collisions};
  const double tail[] = {t.wall_z, t.amplitude_d, t.max_overlap_d};
  std::size_t k = 0;
  for (double v : reals) impl_->observables.at(kObservables[k++].name).append(t.step, t.time, &v);
  for (std::uint64_t v : counts) impl_->observables.at(kObservables[k++].name).append(t.step, t.time, &v);
  for (double v : tail) impl_->observables.at(kObservables[k++].name).append(t.step, t.time, &v);
}

// Closing the file is the only way to be sure every byte HDF5 holds is in it; the copy is
// then renamed over PATH, and PATH.part reopened for the next frames.
void TrajectoryWriter::commit(long step) {
  Impl& m = *impl_;
  m.mark(step, false);
  m.close_all();
  copy_file_atomic(m.part, m.path);
  m.file = open_file(m.part, H5F_ACC_RDWR);
  if (m.file < 0 || !m.open_series()) throw OutputError("cannot reopen " + m.part + ": " + hdf5_reason());
}

const std::string& TrajectoryWriter::part_path() const { return impl_->part; }

void TrajectoryWriter::finish(long step) {
  Impl& m = *impl_;
  m.mark(step, true);
  m.close_all();
  rename_durably(m.part, m.path);
}

std::pair<long, bool> trajectory_progress(const std::string& path) {
  quiet_hdf5();
  hid_t f = open_file(path, H5F_ACC_RDONLY);
  if (f < 0) throw InputError("trajectory " + path + " cannot be opened as HDF5 (damaged or not HDF5)");
  std::int64_t last = -1;
  int complete = 0;
  hid_t params = H5Gopen2(f, "parameters", H5P_DEFAULT);
  if (params >= 0) {
    read_scalar_attribute(params, "last_step", H5T_NATIVE_INT64, last);
    read_scalar_attribute(params, "complete", H5T_NATIVE_INT, complete);
    H5Gclose(params);
  }
  H5Fclose(f);
  return {long(last), complete != 0};
}

std::map<std::string, SeriesFingerprint> trajectory_fingerprint(const std::string& path) {
  quiet_hdf5();
  hid_t f = open_file(path, H5F_ACC_RDONLY);
  if (f < 0) throw InputError("trajectory " + path + " cannot be opened as HDF5");
  std::vector<std::string> names = {"particles/all/position", "particles/all/velocity"};
  for (const auto& o : kObservables) names.push_back(std::string("observables/") + o.name);
  names.push_back(std::string("observables/") + kWallPosition);
  std::map<std::string, SeriesFingerprint> out;
  for (const auto& name : names) {
    if (H5Lexists(f, name.substr(0, name.find('/')).c_str(), H5P_DEFAULT) <= 0) continue;
    hid_t g = H5Gopen2(f, name.c_str(), H5P_DEFAULT);
    if (g < 0) continue;
    SeriesFingerprint fp;
    Fnv1a h;
    for (const char* part : {"step", "time", "value"}) {
      hid_t ds = H5Dopen2(g, part, H5P_DEFAULT);
      if (ds < 0) continue;
      hid_t type = H5Dget_type(ds), native = H5Tget_native_type(type, H5T_DIR_ASCEND);
      hid_t sp = H5Dget_space(ds);
      const hssize_t count = H5Sget_simple_extent_npoints(sp);
      std::vector<unsigned char> buf(std::size_t(count) * H5Tget_size(native));
      if (count > 0) H5Dread(ds, native, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
      if (std::string(part) == "step") {
        std::vector<std::int64_t> steps(static_cast<std::size_t>(count));
        if (count > 0) H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, steps.data());
        fp.steps.assign(steps.begin(), steps.end());
      } else {
        h.add_bytes(buf.data(), buf.size());
      }
      H5Sclose(sp), H5Tclose(native), H5Tclose(type), H5Dclose(ds);
    }
    fp.data_hash = h.hex();
    out[name] = fp;
    H5Gclose(g);
  }
  H5Fclose(f);
  return out;
}

// ---- checkpoint.h5 ----------------------------------------------------------------------
// Attributes of the root: format, step, list_builds, initial_energy, the books, scene_hash,
// content_hash, writer, rng; datasets: scene (resolved TOML), scene_canonical, state/{id, x,
// y, z, vx, vy, vz, fx, fy, fz, wall_touching} in storage order, neighbours/{reference_x,
// reference_y, reference_z, touching}.
namespace {

template <class T>
void write_array(hid_t loc, const char* name, hid_t type, const std::vector<T>& v) {
  hsize_t n = v.size();
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t ds = checked(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
  if (n > 0) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), name);
  H5Dclose(ds), H5Sclose(space);
}

template <class T>
bool read_array(hid_t loc, const char* name, hid_t type, std::vector<T>& v) {
  if (H5Lexists(loc, name, H5P_DEFAULT) <= 0) return false;
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0) return false;
  hid_t sp = H5Dget_space(ds);
  const bool one_d = H5Sget_simple_extent_ndims(sp) == 1;
  const hssize_t n = H5Sget_simple_extent_npoints(sp);
  H5Sclose(sp);
  bool ok = one_d && n >= 0 && n < (hssize_t(1) << 34);
  if (ok) {
    v.resize(std::size_t(n));
    ok = n == 0 || H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
  }
  H5Dclose(ds);
  return ok;
}

}  // namespace

void write_checkpoint_file(const std::string& path, const Checkpoint& c) {
  quiet_hdf5();
  const std::string tmp = path + ".tmp";
  hid_t f = create_file(tmp);
  if (f < 0) throw OutputError("cannot create " + tmp + ": " + hdf5_reason());
  try {
    const State& s = c.state;
    const Books& b = s.books;
    write_scalar_attribute(f, "format", H5T_NATIVE_INT, c.format);
    write_scalar_attribute(f, "step", H5T_NATIVE_INT64, std::int64_t(s.step));
    write_scalar_attribute(f, "list_builds", H5T_NATIVE_INT64, std::int64_t(c.list_builds));
    write_scalar_attribute(f, "initial_energy", H5T_NATIVE_DOUBLE, c.initial_energy);
    write_scalar_attribute(f, "wall_work", H5T_NATIVE_DOUBLE, b.wall_work);
    write_scalar_attribute(f, "dissipated", H5T_NATIVE_DOUBLE, b.dissipated);
    write_scalar_attribute(f, "wall_power_prev", H5T_NATIVE_DOUBLE, b.wall_power_prev);
    write_scalar_attribute(f, "dissipation_prev", H5T_NATIVE_DOUBLE, b.dissipation_prev);
    write_scalar_attribute(f, "collisions", H5T_NATIVE_UINT64, std::uint64_t(b.collisions));
    write_scalar_attribute(f, "wall_collisions", H5T_NATIVE_UINT64, std::uint64_t(b.wall_collisions));
    write_string_attribute(f, "scene_hash", c.scene_hash);
    write_string_attribute(f, "content_hash", c.content_hash);
    write_string_attribute(f, "writer", c.writer);
    write_string_attribute(f, "rng", "none: random numbers are drawn only at initialisation (run.seed)");
    write_string_dataset(f, "scene", c.scene_toml);
    write_string_dataset(f, "scene_canonical", c.scene_canonical);
    hid_t st = checked(H5Gcreate2(f, "state", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "state");
    write_array(st, "id", H5T_NATIVE_UINT32, s.id);
    const char* names[] = {"x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz"};
    const std::vector<double>* arrays[] = {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.fx, &s.fy, &s.fz};
    for (int k = 0; k < 9; ++k) write_array(st, names[k], H5T_NATIVE_DOUBLE, *arrays[k]);
    write_array(st, "wall_touching", H5T_NATIVE_UINT8, s.wall_touching);
    H5Gclose(st);
    hid_t nb = checked(H5Gcreate2(f, "neighbours", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "neighbours");
    write_array(nb, "reference_x", H5T_NATIVE_DOUBLE, c.reference_x);
    write_array(nb, "reference_y", H5T_NATIVE_DOUBLE, c.reference_y);
    write_array(nb, "reference_z", H5T_NATIVE_DOUBLE, c.reference_z);
    write_array(nb, "touching", H5T_NATIVE_UINT8, c.touching);
    H5Gclose(nb);
  } catch (...) {
    H5Fclose(f);
    std::remove(tmp.c_str());
    throw;
  }
  if (H5Fclose(f) < 0) {
    const std::string reason = hdf5_reason();
    std::remove(tmp.c_str());
    throw OutputError("cannot write " + tmp + " (closing it failed: " + reason + ")");
  }
  rename_durably(tmp, path);
}

Checkpoint read_checkpoint_file(const std::string& path) {
  quiet_hdf5();
  auto fail = [&](const std::string& what) -> Checkpoint {
    throw InputError("checkpoint " + path + ": " + what);
  };
  if (!std::filesystem::exists(path))
    fail("not found: there is nothing to resume (run without --resume to start this run)");
  hid_t f = open_file(path, H5F_ACC_RDONLY);
  if (f < 0) fail("cannot be opened as HDF5 (damaged or not a checkpoint)");
  Checkpoint c;
  std::string missing;
  auto need = [&](bool ok, const char* what) {
    if (!ok && missing.empty()) missing = what;
  };
  std::int64_t step = -1, builds = 0;
  std::uint64_t collisions = 0, wall_collisions = 0;
  Books& b = c.state.books;
  need(read_scalar_attribute(f, "format", H5T_NATIVE_INT, c.format), "format");
  need(read_scalar_attribute(f, "step", H5T_NATIVE_INT64, step), "step");
  need(read_scalar_attribute(f, "list_builds", H5T_NATIVE_INT64, builds), "list_builds");
  need(read_scalar_attribute(f, "initial_energy", H5T_NATIVE_DOUBLE, c.initial_energy), "initial_energy");
  need(read_scalar_attribute(f, "wall_work", H5T_NATIVE_DOUBLE, b.wall_work), "wall_work");
  need(read_scalar_attribute(f, "dissipated", H5T_NATIVE_DOUBLE, b.dissipated), "dissipated");
  need(read_scalar_attribute(f, "wall_power_prev", H5T_NATIVE_DOUBLE, b.wall_power_prev), "wall_power_prev");
  need(read_scalar_attribute(f, "dissipation_prev", H5T_NATIVE_DOUBLE, b.dissipation_prev), "dissipation_prev");
  need(read_scalar_attribute(f, "collisions", H5T_NATIVE_UINT64, collisions), "collisions");
  need(read_scalar_attribute(f, "wall_collisions", H5T_NATIVE_UINT64, wall_collisions), "wall_collisions");
  auto string_attr = [&](const char* name, std::string& out) {
    if (H5Aexists(f, name) <= 0) return false;
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    hid_t t = H5Aget_type(a);
    bool ok = H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t);
    if (ok) {
      std::vector<char> buf(H5Tget_size(t) + 1, '\0');
      ok = H5Aread(a, t, buf.data()) >= 0;
      out.assign(buf.data(), std::find(buf.begin(), buf.end() - 1, '\0') - buf.begin());
    }
    H5Tclose(t), H5Aclose(a);
    return ok;
  };
  need(string_attr("scene_hash", c.scene_hash), "scene_hash");
  need(string_attr("content_hash", c.content_hash), "content_hash");
  string_attr("writer", c.writer);
  need(read_string_dataset(f, "scene", c.scene_toml), "scene");
  need(read_string_dataset(f, "scene_canonical", c.scene_canonical), "scene_canonical");
  State& s = c.state;
  need(read_array(f, "state/id", H5T_NATIVE_UINT32, s.id), "state/id");
  const char* names[] = {"state/x", "state/y", "state/z", "state/vx", "state/vy", "state/vz", "state/fx", "state/fy", "state/fz"};
  std::vector<double>* arrays[] = {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.fx, &s.fy, &s.fz};
  for (int k = 0; k < 9; ++k) need(read_array(f, names[k], H5T_NATIVE_DOUBLE, *arrays[k]), names[k]);
  need(read_array(f, "state/wall_touching", H5T_NATIVE_UINT8, s.wall_touching), "state/wall_touching");
  need(read_array(f, "neighbours/reference_x", H5T_NATIVE_DOUBLE, c.reference_x), "neighbours/reference_x");
  need(read_array(f, "neighbours/reference_y", H5T_NATIVE_DOUBLE, c.reference_y), "neighbours/reference_y");
  need(read_array(f, "neighbours/reference_z", H5T_NATIVE_DOUBLE, c.reference_z), "neighbours/reference_z");
  need(read_array(f, "neighbours/touching", H5T_NATIVE_UINT8, c.touching), "neighbours/touching");
  H5Fclose(f);
  if (!missing.empty()) fail("has no readable " + missing + " (damaged or not a vdwgran checkpoint)");
  s.step = long(step);
  c.list_builds = long(builds);
  b.collisions = collisions, b.wall_collisions = wall_collisions;
  validate_checkpoint(c, path);
  return c;
}

}  // namespace vdwgran
