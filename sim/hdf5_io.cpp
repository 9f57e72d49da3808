#include "sim/hdf5_io.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <variant>

#include "h5/h5.hpp"
#include "sim/error.hpp"
#include "sim/files.hpp"
#include "sim/hash.hpp"
#include "sim/observables.hpp"
#include "sim/provenance.hpp"

namespace vdwgran {
namespace {

using h5::Handle;

// An H5MD time series: a group with extensible datasets step [F], time [F], value [F, inner...].
class Series {
 public:
  Series() = default;
  static Series create(const Handle& parent, const std::string& name, std::vector<hsize_t> inner,
                       hid_t value_type, const char* unit) {
    Series s(std::move(inner), value_type);
    s.group_ = h5::create_group(parent, name);
    s.step_ =
        h5::create_extensible_dataset(s.group_, "step", h5::native_type<std::int64_t>(), {}, 4096);
    s.time_ = h5::create_extensible_dataset(s.group_, "time", h5::native_type<double>(), {}, 4096);
    hsize_t per_frame = 1;
    for (hsize_t d : s.inner_) per_frame *= d;
    s.value_ = h5::create_extensible_dataset(s.group_, "value", value_type, s.inner_,
                                             per_frame > 1 ? 1 : 4096);
    if (unit) h5::write_attribute(s.value_, "unit", unit);
    h5::write_attribute(s.time_, "unit", "s");
    return s;
  }
  // An existing series of a file opened for writing; false when it is not there or its value
  // rows are not of the shape `inner`.
  static bool open(const Handle& parent, const std::string& name, std::vector<hsize_t> inner,
                   hid_t value_type, Series& out) {
    Series s(std::move(inner), value_type);
    s.group_ = h5::try_open(parent, name);
    if (!s.group_.valid()) return false;
    s.step_ = h5::try_open(s.group_, "step");
    s.time_ = h5::try_open(s.group_, "time");
    s.value_ = h5::try_open(s.group_, "value");
    if (!s.step_.valid() || !s.time_.valid() || !s.value_.valid()) return false;
    // Rows of another shape would make append() read past the caller's row.
    const std::vector<hsize_t> d = h5::dims(s.value_);
    if (d.empty() || !std::equal(d.begin() + 1, d.end(), s.inner_.begin(), s.inner_.end()))
      return false;
    s.frames_ = std::min({extent(s.step_), extent(s.time_), extent(s.value_)});
    out = std::move(s);
    return true;
  }
  void append(long step, double time, const void* value) {
    const std::int64_t st = step;
    append_one(step_, h5::native_type<std::int64_t>(), &st);
    append_one(time_, h5::native_type<double>(), &time);
    append_one(value_, value_type_, value);
    ++frames_;
  }
  // Keeps the rows whose step is <= `step` (the steps increase along a series).
  void truncate_after(long step) {
    const std::vector<std::int64_t> steps = h5::read_all<std::int64_t>(step_);
    long keep = 0;
    while (keep < frames_ && steps[std::size_t(keep)] <= step) ++keep;
    for (const Handle* ds : {&step_, &time_, &value_}) h5::set_rows(*ds, hsize_t(keep));
    frames_ = keep;
  }
  void close() { step_.close(), time_.close(), value_.close(), group_.close(); }

 private:
  Series(std::vector<hsize_t> inner, hid_t value_type)
      : inner_(std::move(inner)), value_type_(value_type) {}
  static long extent(const Handle& ds) {
    const std::vector<hsize_t> dims = h5::dims(ds);
    return dims.empty() ? 0 : long(dims[0]);
  }
  void append_one(const Handle& ds, hid_t type, const void* data) {
    h5::set_rows(ds, hsize_t(frames_ + 1));
    h5::write_row(ds, hsize_t(frames_), type, data);
  }

  std::vector<hsize_t> inner_;
  hid_t value_type_ = -1;  // a predefined type (h5::native_type): not closed
  Handle group_, step_, time_, value_;
  long frames_ = 0;
};

// The bottom and top wall at every frame, [frames][2] (/observables/wall_z is the bottom wall at
// the thermo rows).
const char* const kWallPosition = "wall_position";

// A series' value type is that of its field of Thermo: counts as unsigned 64-bit integers,
// the rest as doubles.
template <class T>
hid_t member_type(T Thermo::*) {
  return h5::native_type<T>();
}
hid_t value_type(const Observable& o) {
  return std::visit([](auto member) { return member_type(member); }, o.field);
}

// A time-independent element: one value per particle, [N].
void write_per_particle(const Handle& group, const char* name, const std::vector<double>& values,
                        const char* unit) {
  const Handle ds = h5::write_dataset(group, name, values);
  h5::write_attribute(ds, "unit", unit);
}

}  // namespace

struct TrajectoryWriter::Impl {
  std::string path, part;
  std::size_t n = 0;
  Handle file;
  Series position, velocity;
  std::map<std::string, Series> observables;
  Series walls;  // the walls at each frame (absent in files written before it)
  bool has_walls = false;
  std::vector<double> buffer;

  // Opens every series of `file` (after create or reopen); false when one is missing.
  bool open_series() {
    const hid_t real = h5::native_type<double>();
    bool ok = false;
    {
      const Handle all = h5::try_open(file, "particles/all");
      if (!all.valid()) return false;
      ok = Series::open(all, "position", {hsize_t(n), 3}, real, position) &&
           Series::open(all, "velocity", {hsize_t(n), 3}, real, velocity);
    }
    const Handle obs = h5::try_open(file, "observables");
    if (!obs.valid()) return false;
    for (const auto& o : kObservables) {
      Series s;
      ok = ok && Series::open(obs, o.name, {}, value_type(o), s);
      observables[o.name] = std::move(s);
    }
    has_walls = Series::open(obs, kWallPosition, {2}, real, walls);
    return ok;
  }
  void close_all() {
    position.close(), velocity.close(), walls.close();
    for (auto& [k, s] : observables) s.close();
    h5::close_file(file);
  }
  void mark(long step, bool complete) {
    const Handle params = h5::try_open(file, "parameters");
    if (!params.valid()) h5::fail_write(file, "parameters");
    h5::write_attribute(params, "last_step", std::int64_t(step));
    h5::write_attribute(params, "complete", int(complete));
  }
};

TrajectoryWriter::TrajectoryWriter() : impl_(new Impl) {}

TrajectoryWriter::TrajectoryWriter(const std::string& path, const TrajectoryHeader& h)
    : impl_(new Impl) {
  Impl& m = *impl_;
  m.path = path;
  m.part = path + ".part";
  m.n = h.n_particles;
  std::remove(m.part.c_str());
  // HDF5 file format version 2 (superblock 2, the 1.8 object formats), which H5MD recommends
  // (it tracks the creation and modification times of each object); any HDF5 1.8 or later
  // reads it.
  m.file = h5::create_file(m.part, h5::Format::v18);
  {
    const Handle h5md = h5::create_group(m.file, "h5md");
    h5::write_attribute(h5md, "version", std::vector<int>{1, 1});
    // H5MD: the author is the person who ran the program, the creator the program.
    {
      const Handle author = h5::create_group(h5md, "author");
      h5::write_attribute(author, "name", h.author_name);
      if (!h.author_email.empty()) h5::write_attribute(author, "email", h.author_email);
    }
    {
      const Handle creator = h5::create_group(h5md, "creator");
      h5::write_attribute(creator, "name", "vdwgran");
      h5::write_attribute(creator, "version", build_version());
    }
    // The units module 1.0: every dimensionful dataset carries a unit string in SI symbols.
    const Handle modules = h5::create_group(h5md, "modules");
    const Handle units = h5::create_group(modules, "units");
    h5::write_attribute(units, "version", std::vector<int>{1, 0});
    h5::write_attribute(units, "system", "SI");
  }
  {
    const Handle particles = h5::create_group(m.file, "particles");
    const Handle all = h5::create_group(particles, "all");
    {
      const Handle box = h5::create_group(all, "box");
      h5::write_attribute(box, "dimension", 3);
      h5::write_attribute(box, "boundary",
                          std::vector<std::string>{"periodic", "periodic", "none"});
      const Handle edges = h5::write_dataset(box, "edges", std::vector<double>(h.box, h.box + 3));
      h5::write_attribute(edges, "unit", "m");
    }
    const hid_t real = h5::native_type<double>();
    m.position = Series::create(all, "position", {hsize_t(m.n), 3}, real, "m");
    m.velocity = Series::create(all, "velocity", {hsize_t(m.n), 3}, real, "m s-1");
    // Time-independent per-particle elements (every particle alike).
    write_per_particle(all, "diameter", std::vector<double>(m.n, h.diameter), "m");
    write_per_particle(all, "mass", std::vector<double>(m.n, h.mass), "kg");
  }
  {
    const Handle obs = h5::create_group(m.file, "observables");
    for (const auto& o : kObservables)
      m.observables[o.name] = Series::create(obs, o.name, {}, value_type(o), o.unit);
    m.walls = Series::create(obs, kWallPosition, {2}, h5::native_type<double>(), "m");
    m.has_walls = true;
  }
  {
    const Handle params = h5::create_group(m.file, "parameters");
    h5::write_string_dataset(params, "scene", h.scene_toml, h5::StringType::unterminated);
    if (h.scene_toml.size() < 60000) h5::write_attribute(params, "scene", h.scene_toml);
    h5::write_attribute(params, "scene_hash", h.scene_hash);
    {
      const Handle derived = h5::create_group(params, "derived");
      for (const auto& [name, value] : h.derived) h5::write_attribute(derived, name, value);
    }
    const Handle prov = h5::create_group(params, "provenance");
    for (const auto& [name, value] : h.provenance) h5::write_attribute(prov, name, value);
  }
  m.mark(-1, false);
  h5::flush(m.file);
}

std::unique_ptr<TrajectoryWriter> TrajectoryWriter::resume(const std::string& path, long step) {
  if (!std::filesystem::exists(path))
    throw InputError("--resume: the trajectory " + path +
                     " is missing, so the frames before the checkpoint "
                     "are lost; the run cannot be continued (start it again in a new directory)");
  const auto [last, complete] = trajectory_progress(path);
  if (last < step)
    throw InputError("--resume: the trajectory " + path + " holds rows up to step " +
                     std::to_string(last) + " only, but the checkpoint is at step " +
                     std::to_string(step) + "; it is not the trajectory of this checkpoint");
  (void)complete;
  std::unique_ptr<TrajectoryWriter> w(new TrajectoryWriter());
  Impl& m = *w->impl_;
  m.path = path;
  m.part = path + ".part";
  copy_file_atomic(path, m.part);
  m.file = h5::try_open_file(m.part, h5::Mode::write);
  if (!m.file.valid()) throw InputError("--resume: " + path + " cannot be opened as HDF5");
  {  // N from the position frames
    const Handle ds = h5::try_open(m.file, "particles/all/position/value");
    if (!ds.valid())
      throw InputError("--resume: " + path + " has no /particles/all/position/value");
    const std::vector<hsize_t> dims = h5::dims(ds);
    if (dims.size() != 3 || dims[2] != 3)
      throw InputError("--resume: " + path + ": position/value is not [frames, N, 3]");
    m.n = std::size_t(dims[1]);
  }
  if (!m.open_series())
    throw InputError("--resume: " + path + " lacks a series vdwgran writes: not its trajectory");
  m.position.truncate_after(step), m.velocity.truncate_after(step);
  if (m.has_walls) m.walls.truncate_after(step);
  for (auto& [k, s] : m.observables) s.truncate_after(step);
  m.mark(step, false);
  h5::flush(m.file);
  return w;
}

TrajectoryWriter::~TrajectoryWriter() {
  if (impl_ && impl_->file.valid()) {
    try {
      impl_->close_all();
    } catch (...) {
    }
  }
}

void TrajectoryWriter::append_frame(const State& s, double time, double wall_bottom,
                                    double wall_top) {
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
  for (const Observable& o : kObservables) {
    Series& series = impl_->observables.at(o.name);
    visit_value(o, t, [&](const auto& value) { series.append(t.step, t.time, &value); });
  }
}

// Closing the file is the only way to be sure every byte HDF5 holds is in it; the copy is
// then renamed over PATH, and PATH.part reopened for the next frames.
void TrajectoryWriter::commit(long step) {
  Impl& m = *impl_;
  m.mark(step, false);
  m.close_all();
  copy_file_atomic(m.part, m.path);
  m.file = h5::try_open_file(m.part, h5::Mode::write);
  if (!m.file.valid() || !m.open_series())
    throw OutputError("cannot reopen " + m.part + ": " + h5::reason());
}

void TrajectoryWriter::finish(long step) {
  Impl& m = *impl_;
  m.mark(step, true);
  m.close_all();
  rename_durably(m.part, m.path);
}

std::pair<long, bool> trajectory_progress(const std::string& path) {
  const Handle f = h5::try_open_file(path, h5::Mode::read);
  if (!f.valid())
    throw InputError("trajectory " + path + " cannot be opened as HDF5 (damaged or not HDF5)");
  const Handle params = h5::try_open(f, "parameters");
  if (!params.valid()) return {-1, false};
  const long last = long(h5::read_attribute<std::int64_t>(params, "last_step").value_or(-1));
  const bool complete = h5::read_attribute<int>(params, "complete").value_or(0) != 0;
  return {last, complete};
}

std::map<std::string, SeriesFingerprint> trajectory_fingerprint(const std::string& path) {
  const Handle f = h5::try_open_file(path, h5::Mode::read);
  if (!f.valid()) throw InputError("trajectory " + path + " cannot be opened as HDF5");
  std::vector<std::string> names = {"particles/all/position", "particles/all/velocity"};
  for (const auto& o : kObservables) names.push_back(std::string("observables/") + o.name);
  names.push_back(std::string("observables/") + kWallPosition);
  std::map<std::string, SeriesFingerprint> out;
  for (const auto& name : names) {
    const Handle g = h5::try_open(f, name);
    if (!g.valid()) continue;
    SeriesFingerprint fp;
    Fnv1a h;
    for (const char* part : {"step", "time", "value"}) {
      const Handle ds = h5::try_open(g, part);
      if (!ds.valid()) continue;
      if (std::string(part) == "step") {
        const std::vector<std::int64_t> steps = h5::read_all<std::int64_t>(ds);
        fp.steps.assign(steps.begin(), steps.end());
      } else {
        const std::vector<unsigned char> bytes = h5::read_native_bytes(ds);
        h.add_bytes(bytes.data(), bytes.size());
      }
    }
    fp.data_hash = h.hex();
    out[name] = fp;
  }
  return out;
}

// ---- checkpoint.h5 ----------------------------------------------------------------------
// Attributes of the root: format, step, list_builds, initial_energy, the books, scene_hash,
// content_hash, writer, rng; datasets: scene (resolved TOML), scene_canonical, state/{id, one
// per entry of kParticleFields (state.hpp), wall_touching} in storage order,
// neighbours/{reference_x, reference_y, reference_z, touching}.
namespace {

// A 1-D dataset of the checkpoint; false when it is missing, not 1-D or unreadable.
template <class T>
bool read_array(const Handle& loc, const char* name, std::vector<T>& v) {
  try {
    std::vector<hsize_t> shape;
    v = h5::read_dataset<T>(loc, name, &shape);
    return shape.size() == 1;
  } catch (const h5::ReadError&) {
    return false;
  }
}

bool read_string(const Handle& loc, const char* name, std::string& out) {
  try {
    out = h5::read_string_dataset(loc, name);
    return true;
  } catch (const h5::ReadError&) {
    return false;
  }
}

// A scalar attribute into `out`; false when it is missing or not one number.
template <class T>
bool read_scalar(const Handle& obj, const char* name, T& out) {
  const auto v = h5::read_attribute<T>(obj, name);
  if (v) out = *v;
  return v.has_value();
}

void write_checkpoint(const Handle& f, const Checkpoint& c) {
  const State& s = c.state;
  const Books& b = s.books;
  h5::write_attribute(f, "format", c.format);
  h5::write_attribute(f, "step", std::int64_t(s.step));
  h5::write_attribute(f, "list_builds", std::int64_t(c.list_builds));
  h5::write_attribute(f, "initial_energy", c.initial_energy);
  h5::write_attribute(f, "wall_work", b.wall_work);
  h5::write_attribute(f, "dissipated", b.dissipated);
  h5::write_attribute(f, "wall_power_prev", b.wall_power_prev);
  h5::write_attribute(f, "dissipation_prev", b.dissipation_prev);
  h5::write_attribute(f, "collisions", std::uint64_t(b.collisions));
  h5::write_attribute(f, "wall_collisions", std::uint64_t(b.wall_collisions));
  h5::write_attribute(f, "scene_hash", c.scene_hash);
  h5::write_attribute(f, "content_hash", c.content_hash);
  h5::write_attribute(f, "writer", c.writer);
  h5::write_attribute(f, "rng", "none: random numbers are drawn only at initialisation (run.seed)");
  h5::write_string_dataset(f, "scene", c.scene_toml, h5::StringType::unterminated);
  h5::write_string_dataset(f, "scene_canonical", c.scene_canonical, h5::StringType::unterminated);
  {
    const Handle st = h5::create_group(f, "state");
    h5::write_dataset(st, "id", s.id);
    for (const ParticleField& p : kParticleFields) h5::write_dataset(st, p.name, s.*p.array);
    h5::write_dataset(st, "wall_touching", s.wall_touching);
  }
  const Handle nb = h5::create_group(f, "neighbours");
  h5::write_dataset(nb, "reference_x", c.reference_x);
  h5::write_dataset(nb, "reference_y", c.reference_y);
  h5::write_dataset(nb, "reference_z", c.reference_z);
  h5::write_dataset(nb, "touching", c.touching);
}

}  // namespace

// Written to PATH.tmp, closed (every byte in it), then renamed over PATH; a failure removes
// PATH.tmp and leaves PATH as it was.
void write_checkpoint_file(const std::string& path, const Checkpoint& c) {
  const std::string tmp = path + ".tmp";
  try {
    Handle f = h5::create_file(tmp);
    write_checkpoint(f, c);
    h5::close_file(f);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  rename_durably(tmp, path);
}

Checkpoint read_checkpoint_file(const std::string& path) {
  auto fail = [&](const std::string& what) -> Checkpoint {
    throw InputError("checkpoint " + path + ": " + what);
  };
  if (!std::filesystem::exists(path))
    fail("not found: there is nothing to resume (run without --resume to start this run)");
  Handle f = h5::try_open_file(path, h5::Mode::read);
  if (!f.valid()) fail("cannot be opened as HDF5 (damaged or not a checkpoint)");
  Checkpoint c;
  std::string missing;
  auto need = [&](bool ok, const char* what) {
    if (!ok && missing.empty()) missing = what;
  };
  std::int64_t step = -1, builds = 0;
  std::uint64_t collisions = 0, wall_collisions = 0;
  Books& b = c.state.books;
  need(read_scalar(f, "format", c.format), "format");
  need(read_scalar(f, "step", step), "step");
  need(read_scalar(f, "list_builds", builds), "list_builds");
  need(read_scalar(f, "initial_energy", c.initial_energy), "initial_energy");
  need(read_scalar(f, "wall_work", b.wall_work), "wall_work");
  need(read_scalar(f, "dissipated", b.dissipated), "dissipated");
  need(read_scalar(f, "wall_power_prev", b.wall_power_prev), "wall_power_prev");
  need(read_scalar(f, "dissipation_prev", b.dissipation_prev), "dissipation_prev");
  need(read_scalar(f, "collisions", collisions), "collisions");
  need(read_scalar(f, "wall_collisions", wall_collisions), "wall_collisions");
  auto string_attr = [&](const char* name, std::string& out) {
    const auto v = h5::read_string_attribute(f, name);
    if (v) out = *v;
    return v.has_value();
  };
  need(string_attr("scene_hash", c.scene_hash), "scene_hash");
  need(string_attr("content_hash", c.content_hash), "content_hash");
  string_attr("writer", c.writer);
  need(read_string(f, "scene", c.scene_toml), "scene");
  need(read_string(f, "scene_canonical", c.scene_canonical), "scene_canonical");
  State& s = c.state;
  need(read_array(f, "state/id", s.id), "state/id");
  for (const ParticleField& p : kParticleFields) {
    const std::string name = std::string("state/") + p.name;
    need(read_array(f, name.c_str(), s.*p.array), name.c_str());
  }
  need(read_array(f, "state/wall_touching", s.wall_touching), "state/wall_touching");
  need(read_array(f, "neighbours/reference_x", c.reference_x), "neighbours/reference_x");
  need(read_array(f, "neighbours/reference_y", c.reference_y), "neighbours/reference_y");
  need(read_array(f, "neighbours/reference_z", c.reference_z), "neighbours/reference_z");
  need(read_array(f, "neighbours/touching", c.touching), "neighbours/touching");
  f.close();
  if (!missing.empty())
    fail("has no readable " + missing + " (damaged or not a vdwgran checkpoint)");
  s.step = long(step);
  c.list_builds = long(builds);
  b.collisions = collisions, b.wall_collisions = wall_collisions;
  validate_checkpoint(c, path);
  return c;
}

}  // namespace vdwgran
