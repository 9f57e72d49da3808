// HDF5 access for the analysis (reader of H5MD trajectories, writer of analysis.h5).
#include "analysis/h5md_io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <sstream>

#include "sim/error.hpp"

namespace vdwgran::analysis {

namespace {

// Owns one HDF5 identifier and closes it with the matching call.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Id& operator=(Id&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and says whether the close succeeded (for a file: every byte written).
  herr_t close() {
    const herr_t status = id_ >= 0 && close_ != nullptr ? close_(id_) : 0;
    id_ = -1;
    return status;
  }

 private:
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = -1;
  }
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// As many particles as a scene may hold (particles.count): more would not fit in memory.
constexpr std::size_t kMaxParticles = 100000000;

[[noreturn]] void fail(const std::string& file, const std::string& message) {
  throw InputError(file + ": " + message);
}

// Silences HDF5's error printing (errors become InputErrors here), and no clean-up at exit:
// HDF5 1.10 crashes there (H5F__close_cb) when a file failed to close (a full disk), turning
// exit status 2 into a segfault. Every file written here is closed explicitly before it is
// renamed. It must precede HDF5's start-up.
void quiet_hdf5() {
  static const bool no_exit_cleanup = [] { return H5dont_atexit() >= 0; }();
  (void)no_exit_cleanup;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

[[noreturn]] void damaged(const std::string& file, const std::string& path) {
  fail(file, "cannot read /" + path +
                 ": the file is damaged (HDF5 cannot read its structure there; an intact "
                 "trajectory has it)");
}

// True if every component of the relative path exists below loc; a link HDF5 cannot read
// (damaged metadata) is an error, not an absence.
bool exists(const std::string& file, hid_t loc, const std::string& path) {
  std::string prefix;
  std::stringstream parts(path);
  std::string part;
  while (std::getline(parts, part, '/')) {
    if (part.empty()) continue;
    prefix += (prefix.empty() ? "" : "/") + part;
    const htri_t link = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
    if (link < 0) damaged(file, prefix);
    if (link == 0) return false;
    const htri_t object = H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT);
    if (object < 0) damaged(file, prefix);
    if (object == 0) return false;
  }
  return true;
}

Id open_object(hid_t loc, const std::string& path) {
  return Id(H5Oopen(loc, path.c_str(), H5P_DEFAULT), H5Oclose);
}

H5I_type_t type_of(const std::string& file, hid_t loc, const std::string& path) {
  if (!exists(file, loc, path)) return H5I_BADID;
  Id o = open_object(loc, path);
  if (!o.valid()) damaged(file, path);
  return H5Iget_type(o.get());
}

bool is_group(const std::string& file, hid_t loc, const std::string& path) {
  return type_of(file, loc, path) == H5I_GROUP;
}

bool is_dataset(const std::string& file, hid_t loc, const std::string& path) {
  return type_of(file, loc, path) == H5I_DATASET;
}

std::vector<hsize_t> dims_of(hid_t dataset) {
  Id space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::string join_dims(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "[] (scalar)";
  std::string s;
  for (hsize_t d : dims) s += "[" + std::to_string(d) + "]";
  return s;
}

bool is_numeric(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  return c == H5T_INTEGER || c == H5T_FLOAT;
}

std::vector<double> read_doubles(const std::string& file, hid_t loc, const std::string& path) {
  Id d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) fail(file, "cannot open dataset " + path);
  Id type(H5Dget_type(d.get()), H5Tclose);
  if (!is_numeric(type.get())) fail(file, "dataset " + path + " is not numeric");
  Id space(H5Dget_space(d.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!v.empty() &&
      H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
    fail(file, "cannot read dataset " + path);
  }
  return v;
}

std::vector<std::int64_t> read_int64s(const std::string& file, hid_t loc, const std::string& path) {
  Id d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) fail(file, "cannot open dataset " + path);
  Id type(H5Dget_type(d.get()), H5Tclose);
  if (!is_numeric(type.get())) fail(file, "dataset " + path + " is not numeric");
  Id space(H5Dget_space(d.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<std::int64_t> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!v.empty() &&
      H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
    fail(file, "cannot read dataset " + path);
  }
  return v;
}

// Strings of an attribute, fixed-length or variable-length, scalar or array.
std::optional<std::vector<std::string>> read_string_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return std::nullopt;
  Id a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Id type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
  Id space(H5Aget_space(a.get()), H5Sclose);
  const std::size_t n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<std::string> out;
  if (H5Tis_variable_str(type.get()) > 0) {
    Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    std::vector<char*> raw(n, nullptr);
    if (H5Aread(a.get(), mem.get(), raw.data()) < 0) return std::nullopt;
    for (char* s : raw) out.emplace_back(s != nullptr ? s : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, raw.data());
  } else {
    // One byte more than stored: a null-padded "periodic" in 8 bytes keeps all 8 characters
    // when converted to the null-terminated memory type.
    const std::size_t size = H5Tget_size(type.get()) + 1;
    Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), size);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    std::vector<char> raw(n * size + 1, '\0');
    if (H5Aread(a.get(), mem.get(), raw.data()) < 0) return std::nullopt;
    for (std::size_t k = 0; k < n; ++k) {
      const char* s = raw.data() + k * size;
      out.emplace_back(s, strnlen(s, size));
    }
  }
  return out;
}

std::optional<std::vector<double>> read_numeric_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return std::nullopt;
  Id a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Id type(H5Aget_type(a.get()), H5Tclose);
  if (!is_numeric(type.get())) return std::nullopt;
  Id space(H5Aget_space(a.get()), H5Sclose);
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (v.empty() || H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) return std::nullopt;
  return v;
}

// A time axis (step or time) of n samples: an array of n values, or a scalar increment with an
// optional offset attribute (H5MD 1.1 time-dependent data with constant increments).
template <class T>
std::vector<T> read_time_axis(const std::string& file, hid_t loc, const std::string& path,
                              std::size_t n) {
  Id d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) damaged(file, path);
  Id space(H5Dget_space(d.get()), H5Sclose);
  if (H5Sget_simple_extent_type(space.get()) != H5S_SIMPLE &&
      H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
    fail(file, "dataset /" + path + " holds no values (an empty, null dataspace); expected [" +
                   std::to_string(n) + "] (one entry per frame) or a scalar increment");
  }
  const std::vector<hsize_t> dims = dims_of(d.get());
  std::vector<T> out(n);
  if (dims.empty()) {
    const std::vector<double> inc = read_doubles(file, loc, path);
    if (inc.size() != 1) fail(file, "dataset /" + path + " is not a single scalar increment");
    const auto offset = read_numeric_attribute(d.get(), "offset");
    const double o = offset ? (*offset)[0] : 0.0;
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<T>(o + inc[0] * double(i));
    return out;
  }
  if (dims.size() != 1 || dims[0] != n) {
    fail(file, "dataset " + path + " has shape " + join_dims(dims) + ", expected [" +
                   std::to_string(n) + "] (one entry per frame) or a scalar increment");
  }
  if constexpr (std::is_same_v<T, std::int64_t>) {
    return read_int64s(file, loc, path);
  } else {
    return read_doubles(file, loc, path);
  }
}

}  // namespace

struct H5mdReader::Handles {
  Id file;
  std::string position_value;  // path of the position dataset
  bool position_time_series = true;
  std::string box_path;
  std::vector<std::array<double, 3>> box_edges;  // one per position frame
};

H5mdReader::H5mdReader(const std::string& path, const std::string& group)
    : h_(std::make_unique<Handles>()) {
  quiet_hdf5();
  TrajectoryHeader& hd = header_;
  hd.path = path;
  hd.group = group;
  const htri_t hdf5 = H5Fis_hdf5(path.c_str());
  if (hdf5 < 0) fail(path, "cannot open the file (missing or unreadable)");
  if (hdf5 == 0) fail(path, "is not an HDF5 file (an H5MD trajectory is expected)");
  h_->file = Id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!h_->file.valid()) fail(path, "cannot open as HDF5");
  const hid_t f = h_->file.get();

  if (!is_group(path, f, "h5md")) fail(path, "is not an H5MD file: no /h5md group");
  {
    Id h5md = open_object(f, "h5md");
    const auto version = read_numeric_attribute(h5md.get(), "version");
    if (!version || version->size() != 2 || (*version)[0] != 1.0) {
      fail(path, "/h5md attribute version must be int[2] {1, x} (H5MD 1.x)");
    }
    if (is_group(path, f, "h5md/creator")) {
      Id creator = open_object(f, "h5md/creator");
      const auto name = read_string_attribute(creator.get(), "name");
      const auto ver = read_string_attribute(creator.get(), "version");
      hd.creator = (name && !name->empty() ? (*name)[0] : std::string("?")) +
                   (ver && !ver->empty() ? " " + (*ver)[0] : std::string());
    }
  }

  const std::string particles = "particles/" + group;
  if (!is_group(path, f, particles)) fail(path, "no particle group /" + particles);
  const std::string position = particles + "/position";
  if (is_group(path, f, position)) {
    h_->position_value = position + "/value";
  } else if (is_dataset(path, f, position)) {
    h_->position_value = position;  // time-independent positions: one frame
    h_->position_time_series = false;
  } else {
    fail(path, "missing dataset /" + position + "/value (positions)");
  }
  if (!is_dataset(path, f, h_->position_value)) {
    fail(path, "missing dataset /" + h_->position_value + " (positions)");
  }
  {
    Id value(H5Dopen2(f, h_->position_value.c_str(), H5P_DEFAULT), H5Dclose);
    std::vector<hsize_t> dims = dims_of(value.get());
    if (!h_->position_time_series) dims.insert(dims.begin(), 1);
    if (dims.size() != 3 || dims[2] != 3) {
      fail(path, "dataset /" + h_->position_value + " has shape " + join_dims(dims) +
                     ", expected [frames][N][3]");
    }
    hd.n_frames = dims[0];
    hd.n_particles = dims[1];
    const auto unit = read_string_attribute(value.get(), "unit");
    if (unit && !unit->empty()) hd.position_unit = (*unit)[0];
  }
  if (hd.n_frames == 0) fail(path, "dataset /" + h_->position_value + " has no frames");
  if (hd.n_particles == 0) fail(path, "dataset /" + h_->position_value + " has no particles");
  if (hd.n_particles > kMaxParticles) {
    fail(path, "dataset /" + h_->position_value + " declares " + std::to_string(hd.n_particles) +
                   " particles (allowed: at most " + std::to_string(kMaxParticles) + ")");
  }

  if (h_->position_time_series) {
    if (!is_dataset(path, f, position + "/step"))
      fail(path, "missing dataset /" + position + "/step");
    hd.steps = read_time_axis<std::int64_t>(path, f, position + "/step", hd.n_frames);
    if (is_dataset(path, f, position + "/time")) {
      hd.times = read_time_axis<double>(path, f, position + "/time", hd.n_frames);
    }
  } else {
    hd.steps.assign(1, 0);
  }

  // The box: dimension 3, boundary per direction, edges fixed or a time series.
  const std::string box = particles + "/box";
  if (!is_group(path, f, box)) fail(path, "missing group /" + box);
  {
    Id b = open_object(f, box);
    const auto dimension = read_numeric_attribute(b.get(), "dimension");
    if (!dimension || (*dimension)[0] != 3.0) {
      fail(path, "/" + box + " attribute dimension must be 3");
    }
    const auto boundary = read_string_attribute(b.get(), "boundary");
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
  if (is_dataset(path, f, edges)) {
    Id d(H5Dopen2(f, edges.c_str(), H5P_DEFAULT), H5Dclose);
    const std::vector<hsize_t> dims = dims_of(d.get());
    if (dims.size() != 1 || dims[0] != 3) {
      fail(path, "/" + edges + " has shape " + join_dims(dims) +
                     ", expected [3] (only rectangular boxes are supported)");
    }
    h_->box_edges.assign(hd.n_frames, check_edges(read_doubles(path, f, edges), 0, edges));
  } else if (is_group(path, f, edges) && is_dataset(path, f, edges + "/value")) {
    hd.box_time_dependent = true;
    const std::string value = edges + "/value";
    Id d(H5Dopen2(f, value.c_str(), H5P_DEFAULT), H5Dclose);
    const std::vector<hsize_t> dims = dims_of(d.get());
    if (dims.size() != 2 || dims[1] != 3 || dims[0] == 0) {
      fail(path, "/" + value + " has shape " + join_dims(dims) +
                     ", expected [frames][3] (only rectangular boxes are supported)");
    }
    const std::vector<double> all = read_doubles(path, f, value);
    const std::size_t n_box = dims[0];
    std::vector<std::int64_t> box_steps;
    if (is_dataset(path, f, edges + "/step")) {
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

  if (is_group(path, f, "parameters")) {
    Id p = open_object(f, "parameters");
    const auto hash = read_string_attribute(p.get(), "scene_hash");
    if (hash && !hash->empty()) hd.scene_hash = (*hash)[0];
  }
  if (is_group(path, f, "parameters/derived")) {
    Id p = open_object(f, "parameters/derived");
    std::vector<std::string> names;
    const herr_t listed = H5Aiterate2(
        p.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
        [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
          static_cast<std::vector<std::string>*>(data)->emplace_back(name);
          return 0;
        },
        &names);
    if (listed < 0) damaged(path, "parameters/derived (its attributes)");
    for (const std::string& name : names) {
      const auto v = read_numeric_attribute(p.get(), name.c_str());
      if (v && v->size() == 1) hd.derived[name] = (*v)[0];
    }
    if (hd.derived.count("diameter")) hd.diameter_m = hd.derived["diameter"];
  }
}

H5mdReader::~H5mdReader() = default;

namespace {

// Whether HDF5 holds stored data for frame `frame` of a [frames][N][3] dataset: a frame that
// was declared (the dataset extended) but never written reads as the fill value, zeros, which
// would pass for particles piled at the origin.
bool frame_written(hid_t dataset, std::size_t frame, std::size_t n) {
  Id plist(H5Dget_create_plist(dataset), H5Pclose);
  const H5D_layout_t layout = H5Pget_layout(plist.get());
  if (layout == H5D_COMPACT) return true;
  if (layout != H5D_CHUNKED) {
    H5D_space_status_t status{};
    return H5Dget_space_status(dataset, &status) >= 0 && status == H5D_SPACE_STATUS_ALLOCATED;
  }
  hsize_t chunk[3] = {1, 1, 1};
  if (H5Pget_chunk(plist.get(), 3, chunk) != 3)
    return true;  // not [frames][N][3]: let the read decide
  auto stored = [&](hsize_t row_chunk) {
    for (hsize_t k = 0; k < 3; k += chunk[2]) {
      const hsize_t offset[3] = {frame - frame % chunk[0], row_chunk * chunk[1], k};
      unsigned filters = 0;
      haddr_t address = HADDR_UNDEF;
      hsize_t size = 0;
      if (H5Dget_chunk_info_by_coord(dataset, offset, &filters, &address, &size) < 0 ||
          address == HADDR_UNDEF) {
        return false;
      }
    }
    return true;
  };
  // The chunks of the frame's rows: all of them, or 4096 spread over them and the last.
  const hsize_t row_chunks = (n + chunk[1] - 1) / chunk[1];
  const hsize_t step = std::max<hsize_t>(1, row_chunks / 4096);
  for (hsize_t c = 0; c < row_chunks; c += step)
    if (!stored(c)) return false;
  return stored(row_chunks - 1);
}

}  // namespace

std::vector<double> H5mdReader::positions(std::size_t frame) const {
  const TrajectoryHeader& hd = header_;
  std::vector<double> out(hd.n_particles * 3);
  Id d(H5Dopen2(h_->file.get(), h_->position_value.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) damaged(hd.path, h_->position_value);
  if (!frame_written(d.get(), h_->position_time_series ? frame : 0, hd.n_particles)) {
    fail(hd.path, "frame " + std::to_string(frame) + " of /" + h_->position_value +
                      " was declared but never written (no data stored: the writer stopped "
                      "or the dataset was extended); choose other --frames");
  }
  Id space(H5Dget_space(d.get()), H5Sclose);
  herr_t status;
  if (h_->position_time_series) {
    const hsize_t start[3] = {frame, 0, 0};
    const hsize_t count[3] = {1, hd.n_particles, 3};
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    Id mem(H5Screate_simple(3, count, nullptr), H5Sclose);
    status = H5Dread(d.get(), H5T_NATIVE_DOUBLE, mem.get(), space.get(), H5P_DEFAULT, out.data());
  } else {
    status = H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  }
  if (status < 0) {
    fail(hd.path, "cannot read frame " + std::to_string(frame) + " of /" + h_->position_value);
  }
  return out;
}

std::array<double, 3> H5mdReader::edges(std::size_t frame) const { return h_->box_edges[frame]; }

// ---------------------------------------------------------------------------------------------
// analysis.h5

namespace {

// The file being written, for the messages of a failed write (full disk, read-only).
thread_local std::string g_writing;

[[noreturn]] void write_failed(const std::string& what) {
  const int e = errno;
  throw OutputError("cannot write " + g_writing + " (" + what +
                    "): " + (e != 0 ? std::strerror(e) : "HDF5 write error"));
}

void check(herr_t status, const std::string& what) {
  if (status < 0) write_failed(what);
}

Id create_group(hid_t loc, const std::string& name) {
  Id g(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) write_failed("group " + name);
  return g;
}

void write_array(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type,
                 const std::vector<hsize_t>& dims, const void* data) {
  Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Id d(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
       H5Dclose);
  if (!d.valid()) write_failed("dataset " + name);
  check(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
}

void write(hid_t loc, const std::string& name, const std::vector<double>& v) {
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {v.size()}, v.data());
}

void write(hid_t loc, const std::string& name, const std::vector<int>& v) {
  write_array(loc, name, H5T_NATIVE_INT, H5T_STD_I32LE, {v.size()}, v.data());
}

void write(hid_t loc, const std::string& name, const std::vector<std::int64_t>& v) {
  write_array(loc, name, H5T_NATIVE_INT64, H5T_STD_I64LE, {v.size()}, v.data());
}

void write(hid_t loc, const std::string& name, const std::vector<std::uint8_t>& v) {
  write_array(loc, name, H5T_NATIVE_UINT8, H5T_STD_U8LE, {v.size()}, v.data());
}

// rows of equal length as a [rows][cols] dataset.
void write_rows(hid_t loc, const std::string& name, const std::vector<std::vector<double>>& rows) {
  const std::size_t cols = rows.empty() ? 0 : rows[0].size();
  std::vector<double> flat;
  flat.reserve(rows.size() * cols);
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  write_array(loc, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {rows.size(), cols}, flat.data());
}

Id vlen_string_type() {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

void write(hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  std::vector<const char*> raw;
  for (const std::string& s : v) raw.push_back(s.c_str());
  Id t = vlen_string_type();
  write_array(loc, name, t.get(), t.get(), {v.size()}, raw.data());
}

void attribute(hid_t obj, const std::string& name, double value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
       H5Aclose);
  check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), name);
}

void attribute(hid_t obj, const std::string& name, int value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(obj, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
       H5Aclose);
  check(H5Awrite(a.get(), H5T_NATIVE_INT, &value), name);
}

void attribute(hid_t obj, const std::string& name, const std::string& value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id t = vlen_string_type();
  Id a(H5Acreate2(obj, name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* raw = value.c_str();
  check(H5Awrite(a.get(), t.get(), &raw), name);
}

template <class F>
std::vector<double> per_frame(const AnalysisReport& r, F get) {
  std::vector<double> v;
  for (const FrameRecord& f : r.frames) v.push_back(static_cast<double>(get(f)));
  return v;
}

void write_thresholds(hid_t g, const AnalysisOptions& o) {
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
  quiet_hdf5();
  if (H5Fis_hdf5(path.c_str()) <= 0) return false;
  Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) return false;
  const auto creator = read_string_attribute(file.get(), "creator");
  return creator && creator->size() == 1 && (*creator)[0] == "vdwgran analyze";
}

void write_analysis_h5(const std::string& path, const AnalysisReport& r) {
  quiet_hdf5();
  g_writing = path;
  errno = 0;
  Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) write_failed("create");
  const hid_t f = file.get();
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
    Id g = create_group(f, "thresholds");
    write_thresholds(g.get(), r.options);
  }

  const std::size_t nf = r.frames.size();
  {
    Id g = create_group(f, "frames");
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
    write(g.get(), "index", index);
    write(g.get(), "step", step);
    write(g.get(), "time", time);
    write(g.get(), "phase", phase);
    write(g.get(), "phase_reason", reason);
    write(g.get(), "dense_fraction",
          per_frame(r, [](auto& x) { return x.metrics.dense_fraction; }));
    write(g.get(), "crystalline_fraction",
          per_frame(r, [](auto& x) { return x.metrics.crystalline_fraction; }));
    write(g.get(), "dense_crystalline_fraction",
          per_frame(r, [](auto& x) { return x.metrics.dense_crystalline_fraction; }));
    write(g.get(), "mean_z", per_frame(r, [](auto& x) { return x.metrics.mean_z; }));
    write(g.get(), "mean_z_dense", per_frame(r, [](auto& x) { return x.metrics.mean_z_dense; }));
    write(g.get(), "mean_z_crystalline",
          per_frame(r, [](auto& x) { return x.metrics.mean_z_crystalline; }));
    write(g.get(), "mean_q6", per_frame(r, [](auto& x) { return x.metrics.mean_q6; }));
    write(g.get(), "mean_q6_dense", per_frame(r, [](auto& x) { return x.metrics.mean_q6_dense; }));
    write(g.get(), "mean_local_phi",
          per_frame(r, [](auto& x) { return x.metrics.mean_local_phi; }));
    write(g.get(), "largest_cluster",
          per_frame(r, [](auto& x) { return x.metrics.largest_cluster; }));
    write(g.get(), "largest_solid_cluster",
          per_frame(r, [](auto& x) { return x.metrics.largest_solid_cluster; }));
    write(g.get(), "largest_dense_cluster",
          per_frame(r, [](auto& x) { return x.metrics.largest_dense_cluster; }));
    write(g.get(), "plug_crystalline_fraction",
          per_frame(r, [](auto& x) { return x.metrics.plug_crystalline_fraction; }));
    write(g.get(), "largest_solid_cluster_fraction",
          per_frame(r, [](auto& x) { return x.metrics.largest_solid_cluster_fraction; }));
    write(g.get(), "plug_fraction", per_frame(r, [](auto& x) { return x.evidence.plug_fraction; }));
    write(g.get(), "plug_local_phi",
          per_frame(r, [](auto& x) { return x.evidence.plug_local_phi; }));
    write(g.get(), "rest_local_phi",
          per_frame(r, [](auto& x) { return x.evidence.rest_local_phi; }));
    for (auto [name, s] : {std::pair{"fcc_fraction", Structure::kFcc},
                           {"hcp_fraction", Structure::kHcp},
                           {"bcc_fraction", Structure::kBcc},
                           {"ico_fraction", Structure::kIco},
                           {"other_fraction", Structure::kOther}}) {
      write(g.get(), name,
            per_frame(r, [s = s](auto& x) { return x.metrics.structure_fractions[int(s)]; }));
    }
    write(g.get(), "largest_cluster_fraction",
          per_frame(r, [](auto& x) { return x.evidence.largest_cluster_fraction; }));
    write(g.get(), "largest_cluster_spans_x",
          per_frame(r, [](auto& x) { return x.evidence.largest_cluster_spans_x ? 1.0 : 0.0; }));
    write(g.get(), "profile_max", per_frame(r, [](auto& x) { return x.evidence.profile_max; }));
    write(g.get(), "profile_min", per_frame(r, [](auto& x) { return x.evidence.profile_min; }));
    write(g.get(), "seconds", per_frame(r, [](auto& x) { return x.seconds; }));

    Id h = create_group(g.get(), "histograms");
    attribute(h.get(), "contents",
              std::string("counts per frame; q bins on [0,1], Z bins 0..z_max, "
                          "x_profile filling fraction per x bin"));
    auto rows = [&](auto get) {
      std::vector<std::vector<double>> out;
      for (const FrameRecord& fr : r.frames) out.push_back(get(fr.histograms));
      return out;
    };
    if (nf > 0) {
      write_rows(h.get(), "q6", rows([](auto& x) { return x.q6; }));
      write_rows(h.get(), "q6_dense", rows([](auto& x) { return x.q6_dense; }));
      write_rows(h.get(), "q4", rows([](auto& x) { return x.q4; }));
      write_rows(h.get(), "q4_dense", rows([](auto& x) { return x.q4_dense; }));
      write_rows(h.get(), "z", rows([](auto& x) { return x.z; }));
      write_rows(h.get(), "z_dense", rows([](auto& x) { return x.z_dense; }));
      write_rows(h.get(), "z_crystalline", rows([](auto& x) { return x.z_crystalline; }));
      write_rows(h.get(), "x_profile", rows([](auto& x) { return x.x_profile; }));
    }
  }
  {
    Id g = create_group(f, "average");
    attribute(g.get(), "contents",
              std::string("averages over the analysed frames first..last (count of them); "
                          "histograms as probability densities"));
    attribute(g.get(), "first", static_cast<int>(r.average_first));
    attribute(g.get(), "last", static_cast<int>(r.average_last));
    attribute(g.get(), "count", static_cast<int>(r.average_count));
    write(g.get(), "q_edges", bin_edges(r.options.q_bins, 0.0, 1.0));
    write(g.get(), "q6", r.q6);
    write(g.get(), "q6_dense", r.q6_dense);
    write(g.get(), "q4", r.q4);
    write(g.get(), "q4_dense", r.q4_dense);
    std::vector<int> z_values;
    for (int z = 0; z <= r.options.z_max; ++z) z_values.push_back(z);
    write(g.get(), "z_values", z_values);
    write(g.get(), "z", r.z);
    write(g.get(), "z_dense", r.z_dense);
    write(g.get(), "z_crystalline", r.z_crystalline);
    write(g.get(), "x_bin_centres_d", r.x_bin_centres_d);
    write(g.get(), "x_profile", r.x_profile);
    write(g.get(), "x_profile_centred", r.x_profile_centred);
    std::vector<double> peaks;
    for (const Peak& p : r.q6_peaks_dense) peaks.push_back(p.position);
    write(g.get(), "q6_peaks_dense", peaks);
    attribute(g.get(), "fcc_fraction", r.mean.structure_fractions[int(Structure::kFcc)]);
    attribute(g.get(), "hcp_fraction", r.mean.structure_fractions[int(Structure::kHcp)]);
    attribute(g.get(), "bcc_fraction", r.mean.structure_fractions[int(Structure::kBcc)]);
    attribute(g.get(), "ico_fraction", r.mean.structure_fractions[int(Structure::kIco)]);
    attribute(g.get(), "other_fraction", r.mean.structure_fractions[int(Structure::kOther)]);
  }
  {
    Id g = create_group(f, "nucleation");
    attribute(g.get(), "size", r.options.nucleus_size);
    attribute(g.get(), "frame", r.nucleation_frame ? static_cast<int>(*r.nucleation_frame) : -1);
    attribute(g.get(), "step",
              r.nucleation_step ? static_cast<double>(*r.nucleation_step) : std::nan(""));
    attribute(g.get(), "time", r.nucleation_time.value_or(std::nan("")));
    attribute(g.get(), "growth_rate_per_s", r.growth_rate_per_s.value_or(std::nan("")));
    attribute(g.get(), "growth_frames", static_cast<int>(r.growth_frames));
    attribute(g.get(), "rule",
              std::string("the first analysed frame whose largest solid cluster holds >= size "
                          "particles; frame -1 (step, time NaN) if none does"));
  }
  {
    Id g = create_group(f, "rdf");
    attribute(g.get(), "normalisation", r.rdf.normalisation);
    attribute(g.get(), "volume_d3", r.rdf.volume);
    attribute(g.get(), "slab_thickness_d", r.rdf.slab_thickness);
    attribute(g.get(), "dr_d", r.options.rdf_dr_d);
    attribute(g.get(), "r_max_d", r.rdf_r_max_used);
    write(g.get(), "r_lo", r.rdf.r_lo);
    write(g.get(), "r", r.rdf.r_mid);
    write(g.get(), "g", r.rdf.g);
    write(g.get(), "edge_fraction", r.rdf.edge_fraction);
    write(g.get(), "cumulative_pairs", r.rdf.cumulative_pairs);
  }
  if (nf > 0) {
    Id g = create_group(f, "last_frame");
    const FrameRecord& last = r.frames.back();
    attribute(g.get(), "index", static_cast<int>(last.index));
    attribute(g.get(), "step", static_cast<double>(last.step));
    const FrameAnalysis& a = r.last_frame;
    write(g.get(), "q6", a.q6);
    write(g.get(), "q4", a.q4);
    write(g.get(), "z", a.z);
    write(g.get(), "solid_bonds", a.solid_bonds);
    write(g.get(), "crystalline", a.crystalline);
    write(g.get(), "structure", a.structure);
    {
      Id d(H5Dopen2(g.get(), "structure", H5P_DEFAULT), H5Dclose);
      attribute(d.get(), "legend", std::string(kStructureLegend));
      attribute(d.get(), "method",
                std::string("adaptive common-neighbour analysis "
                            "(Stukowski 2012)"));
    }
    write(g.get(), "dense", a.dense);
    write(g.get(), "local_phi", a.local_phi);
    write(g.get(), "cluster_label", a.cluster_label);
    write(g.get(), "solid_cluster_label", a.solid_cluster_label);
    write(g.get(), "dense_cluster_label", a.dense_cluster_label);
  }
  check(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush");
  check(file.close(), "close");
}

}  // namespace vdwgran::analysis
