#include "sim/h5md_writer.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "sim/provenance.hpp"
#include "sim/error.hpp"

namespace vdwgran {
namespace {

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
}
hid_t checked(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("HDF5: ") + what + " failed");
  return id;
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
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t attr = checked(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, &value), name);
  H5Aclose(attr), H5Sclose(space);
}

void write_string_dataset(hid_t loc, const char* name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t ds = checked(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, value.empty() ? "" : value.data()), name);
  H5Dclose(ds), H5Sclose(space), H5Tclose(type);
}

// An H5MD time series: a group with extensible datasets step [F], time [F], value [F, inner...].
class Series {
 public:
  Series() = default;
  Series(hid_t parent, const std::string& name, std::vector<hsize_t> inner, hid_t value_type, const char* unit)
      : inner_(std::move(inner)), value_type_(value_type) {
    group_ = checked(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), name.c_str());
    step_ = make(group_, "step", {}, H5T_NATIVE_INT64, 4096);
    time_ = make(group_, "time", {}, H5T_NATIVE_DOUBLE, 4096);
    hsize_t per_frame = 1;
    for (hsize_t d : inner_) per_frame *= d;
    value_ = make(group_, "value", inner_, value_type, per_frame > 1 ? 1 : 4096);
    if (unit) write_string_attribute(value_, "unit", unit);
    write_string_attribute(time_, "unit", "s");
  }
  void append(long step, double time, const void* value) {
    std::int64_t st = step;
    append_one(step_, {}, H5T_NATIVE_INT64, &st);
    append_one(time_, {}, H5T_NATIVE_DOUBLE, &time);
    append_one(value_, inner_, value_type_, value);
    ++frames_;
  }
  void close() {
    for (hid_t* h : {&step_, &time_, &value_})
      if (*h >= 0) H5Dclose(*h), *h = -1;
    if (group_ >= 0) H5Gclose(group_), group_ = -1;
  }

 private:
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

}  // namespace

struct TrajectoryWriter::Impl {
  std::string path, part;
  std::size_t n = 0;
  double box[3] = {0, 0, 0};
  hid_t file = -1;
  Series position, velocity;
  std::map<std::string, Series> observables;
  std::vector<double> buffer;
};

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryHeader& h) : impl_(new Impl) {
  Impl& m = *impl_;
  m.path = path;
  m.part = path + ".part";
  m.n = h.n_particles;
  for (int k = 0; k < 3; ++k) m.box[k] = h.box[k];
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::remove(m.part.c_str());
  m.file = H5Fcreate(m.part.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (m.file < 0) throw InputError("cannot create " + m.part + " (check the run directory is writable)");

  hid_t h5md = H5Gcreate2(m.file, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  {
    int version[2] = {1, 1};
    hsize_t two = 2;
    hid_t space = H5Screate_simple(1, &two, nullptr);
    hid_t attr = H5Acreate2(h5md, "version", H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, H5T_NATIVE_INT, version);
    H5Aclose(attr), H5Sclose(space);
    hid_t author = H5Gcreate2(h5md, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_string_attribute(author, "name", "vdwgran");
    H5Gclose(author);
    hid_t creator = H5Gcreate2(h5md, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    write_string_attribute(creator, "name", "vdwgran");
    write_string_attribute(creator, "version", build_version());
    H5Gclose(creator);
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
  m.position = Series(all, "position", {hsize_t(m.n), 3}, H5T_NATIVE_DOUBLE, "m");
  m.velocity = Series(all, "velocity", {hsize_t(m.n), 3}, H5T_NATIVE_DOUBLE, "m s-1");
  H5Gclose(all), H5Gclose(particles);

  hid_t obs = H5Gcreate2(m.file, "observables", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const auto& o : kObservables)
    m.observables.emplace(o.name, Series(obs, o.name, {}, o.integer ? H5T_NATIVE_UINT64 : H5T_NATIVE_DOUBLE, o.unit));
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
  flush();
}

TrajectoryWriter::~TrajectoryWriter() {
  if (impl_ && impl_->file >= 0) {
    impl_->position.close(), impl_->velocity.close();
    for (auto& [k, s] : impl_->observables) s.close();
    H5Fclose(impl_->file);
  }
}

void TrajectoryWriter::append_frame(const State& s, double time) {
  Impl& m = *impl_;
  m.buffer.resize(3 * m.n);
  // Rows in particle-id order, whatever the storage order.
  for (std::size_t i = 0; i < m.n; ++i) {
    double* row = &m.buffer[3 * std::size_t(s.id[i])];
    // Between neighbour rebuilds x, y may stray half a skin outside the box: wrap the copy.
    row[0] = s.x[i] - m.box[0] * std::floor(s.x[i] / m.box[0]);
    row[1] = s.y[i] - m.box[1] * std::floor(s.y[i] / m.box[1]);
    row[2] = s.z[i];
  }
  m.position.append(s.step, time, m.buffer.data());
  for (std::size_t i = 0; i < m.n; ++i) {
    double* row = &m.buffer[3 * std::size_t(s.id[i])];
    row[0] = s.vx[i], row[1] = s.vy[i], row[2] = s.vz[i];
  }
  m.velocity.append(s.step, time, m.buffer.data());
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

void TrajectoryWriter::flush() { H5Fflush(impl_->file, H5F_SCOPE_GLOBAL); }

const std::string& TrajectoryWriter::part_path() const { return impl_->part; }

void TrajectoryWriter::finish() {
  Impl& m = *impl_;
  m.position.close(), m.velocity.close();
  for (auto& [k, s] : m.observables) s.close();
  if (H5Fclose(m.file) < 0) throw std::runtime_error("HDF5: closing " + m.part + " failed");
  m.file = -1;
  if (std::rename(m.part.c_str(), m.path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + m.part + " to " + m.path);
}

}  // namespace vdwgran
