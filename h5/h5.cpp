#include "h5/h5.hpp"

#include <algorithm>
#include <cstring>

namespace vdwgran::h5 {

ReadError::ReadError(const std::string& file_, const std::string& object_, const std::string& what)
    : InputError(file_ + ": " + what), file(file_), object(object_) {}

WriteError::WriteError(const std::string& file_, const std::string& object_, const std::string& why)
    : OutputError("cannot write " + file_ +
                  (object_.empty() || object_ == "/" ? "" : " (" + object_ + ")") + ": " + why),
      file(file_),
      object(object_) {}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    o.id_ = -1;
  }
  return *this;
}

herr_t Handle::close() {
  if (id_ < 0) return 0;
  const hid_t id = id_;
  id_ = -1;
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      return H5Fclose(id);
    case H5I_GROUP:
      return H5Gclose(id);
    case H5I_DATASET:
      return H5Dclose(id);
    case H5I_ATTR:
      return H5Aclose(id);
    case H5I_DATATYPE:
      return H5Tclose(id);
    case H5I_DATASPACE:
      return H5Sclose(id);
    case H5I_GENPROP_LST:
      return H5Pclose(id);
    default:
      return H5Idec_ref(id) < 0 ? -1 : 0;
  }
}

// ---- errors ------------------------------------------------------------------------------

void quiet() {
  static const bool no_exit_cleanup = [] { return H5dont_atexit() >= 0; }();
  (void)no_exit_cleanup;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string reason() {
  std::string out;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto& found = *static_cast<std::string*>(data);
        const std::string desc = e->desc != nullptr ? e->desc : "";
        const auto at = desc.find("error message = '");
        if (at != std::string::npos) {
          const auto from = at + 17;
          found = desc.substr(from, desc.find('\'', from) - from);
          return 1;  // the system's reason: stop here
        }
        if (found.empty()) found = desc;
        return 0;
      },
      &out);
  return out.empty() ? "HDF5 error" : out;
}

std::string file_name(hid_t obj) {
  if (obj < 0) return "";
  const ssize_t n = H5Fget_name(obj, nullptr, 0);
  if (n <= 0) return "";
  std::string s(std::size_t(n) + 1, '\0');
  H5Fget_name(obj, s.data(), s.size());
  s.resize(std::size_t(n));
  return s;
}

std::string object_path(hid_t loc, const std::string& name) {
  std::string base;
  if (loc >= 0 && H5Iget_type(loc) != H5I_FILE) {
    const ssize_t n = H5Iget_name(loc, nullptr, 0);
    if (n > 0) {
      base.assign(std::size_t(n) + 1, '\0');
      H5Iget_name(loc, base.data(), base.size());
      base.resize(std::size_t(n));
    }
  }
  if (name.empty() || name == ".") return base.empty() ? "/" : base;
  if (name[0] == '@') return (base.empty() ? "/" : base) + name;  // an attribute
  if (name[0] == '/') return name;
  return (base.empty() || base == "/" ? "/" : base + "/") + name;
}

void fail_read(hid_t loc, const std::string& name, const std::string& what) {
  throw ReadError(file_name(loc), object_path(loc, name), what);
}

void fail_write(hid_t loc, const std::string& name) {
  const std::string why = reason();  // before the calls below clear HDF5's error stack
  throw WriteError(file_name(loc), object_path(loc, name), why);
}

herr_t check_write(herr_t status, hid_t loc, const std::string& name) {
  if (status < 0) fail_write(loc, name);
  return status;
}

namespace {

Handle checked_write(hid_t id, hid_t loc, const std::string& name) {
  if (id < 0) fail_write(loc, name);
  return Handle(id);
}

[[noreturn]] void damaged(hid_t loc, const std::string& path) {
  fail_read(loc, path,
            "cannot read " + object_path(loc, path) +
                ": the file is damaged (HDF5 cannot read its structure there)");
}

bool is_numeric(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  return c == H5T_INTEGER || c == H5T_FLOAT;
}

// A copy of H5T_C_S1 for fixed strings of `width` bytes or variable-length ones.
Handle string_type(StringType type, std::size_t width) {
  Handle t(H5Tcopy(H5T_C_S1));
  if (type == StringType::variable) {
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
  } else {
    H5Tset_size(t, std::max<std::size_t>(width, 1));
    if (type == StringType::padded) H5Tset_strpad(t, H5T_STR_NULLPAD);
  }
  return t;
}

// Strings of an attribute or dataset object `obj` of type `type` over `space`: fixed-length
// or variable-length. read(mem_type, buffer) reads them; false when it fails.
template <class Read>
bool read_strings(hid_t type, hid_t space, Read read, std::vector<std::string>& out) {
  const hssize_t count = H5Sget_simple_extent_npoints(space);
  if (count < 0 || count > (hssize_t(1) << 24)) return false;
  const std::size_t n = std::size_t(count);
  Handle mem(H5Tcopy(H5T_C_S1));
  H5Tset_cset(mem, H5Tget_cset(type));
  if (H5Tis_variable_str(type) > 0) {
    H5Tset_size(mem, H5T_VARIABLE);
    std::vector<char*> raw(n, nullptr);
    if (n > 0 && !read(mem.get(), raw.data())) return false;
    for (char* s : raw) out.emplace_back(s != nullptr ? s : "");
    if (n > 0) H5Dvlen_reclaim(mem, space, H5P_DEFAULT, raw.data());
    return true;
  }
  // One byte more than stored: a null-padded "periodic" in 8 bytes keeps all 8 characters
  // when converted to the null-terminated memory type.
  const std::size_t size = H5Tget_size(type) + 1;
  H5Tset_size(mem, size);
  std::vector<char> raw(n * size + 1, '\0');
  if (n > 0 && !read(mem.get(), raw.data())) return false;
  for (std::size_t k = 0; k < n; ++k) {
    const char* s = raw.data() + k * size;
    out.emplace_back(s, strnlen(s, size));
  }
  return true;
}

// The fixed-width buffer of strings for a type of `width` bytes.
std::vector<char> pack(const std::vector<std::string>& values, std::size_t width) {
  std::vector<char> buf(width * values.size() + 1, '\0');
  for (std::size_t k = 0; k < values.size(); ++k)
    values[k].copy(&buf[k * width], std::min(values[k].size(), width));
  return buf;
}

std::size_t string_width(const std::vector<std::string>& values, StringType type) {
  std::size_t width = 1;
  for (const auto& v : values)
    width = std::max(width, v.size() + (type == StringType::terminated ? 1 : 0));
  return width;
}

}  // namespace

// ---- files ---------------------------------------------------------------------------------

namespace {

// Without locks, and without failing where the file system has none. HDF5 before 1.10.7 has no
// such call; HDF5_USE_FILE_LOCKING=FALSE in the environment does it there.
Handle file_access(Format format) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl, false, true);
#endif
  if (format == Format::v18) H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_V18);
  return fapl;
}

}  // namespace

Probe probe(const std::string& path) {
  quiet();
  const htri_t is = H5Fis_hdf5(path.c_str());
  return is < 0 ? Probe::unreadable : is == 0 ? Probe::not_hdf5 : Probe::hdf5;
}

Handle try_open_file(const std::string& path, Mode mode) {
  quiet();
  const Handle fapl = file_access(Format::default_format);
  return Handle(H5Fopen(path.c_str(), mode == Mode::read ? H5F_ACC_RDONLY : H5F_ACC_RDWR, fapl));
}

Handle open_file(const std::string& path, Mode mode) {
  Handle f = try_open_file(path, mode);
  if (!f.valid()) throw ReadError(path, "/", "cannot be opened as HDF5 (damaged, or not HDF5)");
  return f;
}

Handle create_file(const std::string& path, Format format) {
  quiet();
  const Handle fapl = file_access(format);
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
  if (!f.valid()) {
    const std::string why = reason();
    throw OutputError("cannot create " + path + ": " + why);
  }
  return f;
}

void flush(hid_t file) { check_write(H5Fflush(file, H5F_SCOPE_GLOBAL), file, ""); }

void close_file(Handle& file) {
  const std::string name = file_name(file);
  if (file.close() < 0) {
    const std::string why = reason();
    throw OutputError("cannot write " + name + " (closing it failed: " + why + ")");
  }
}

// ---- objects -------------------------------------------------------------------------------

bool exists(hid_t loc, const std::string& path) {
  std::string prefix;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    const std::string part = path.substr(start, slash == std::string::npos ? slash : slash - start);
    start = slash == std::string::npos ? path.size() + 1 : slash + 1;
    if (part.empty() || part == ".") continue;
    prefix += (prefix.empty() ? "" : "/") + part;
    const htri_t link = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
    if (link < 0) damaged(loc, prefix);
    if (link == 0) return false;
    const htri_t object = H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT);
    if (object < 0) damaged(loc, prefix);
    if (object == 0) return false;
  }
  return true;
}

namespace {

H5I_type_t type_of(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) return H5I_BADID;
  const Handle o(H5Oopen(loc, path.c_str(), H5P_DEFAULT));
  if (!o.valid()) damaged(loc, path);
  return H5Iget_type(o);
}

}  // namespace

Handle try_open(hid_t loc, const std::string& path) {
  try {
    if (!exists(loc, path)) return Handle();
  } catch (const ReadError&) {
    return Handle();
  }
  return Handle(H5Oopen(loc, path.c_str(), H5P_DEFAULT));
}

bool is_group(hid_t loc, const std::string& path) { return type_of(loc, path) == H5I_GROUP; }
bool is_dataset(hid_t loc, const std::string& path) { return type_of(loc, path) == H5I_DATASET; }

Handle open_object(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) fail_read(loc, path, "has no " + object_path(loc, path));
  Handle o(H5Oopen(loc, path.c_str(), H5P_DEFAULT));
  if (!o.valid()) damaged(loc, path);
  return o;
}

Handle open_group(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) fail_read(loc, path, "has no group " + object_path(loc, path));
  Handle g(H5Gopen2(loc, path.c_str(), H5P_DEFAULT));
  if (!g.valid())
    fail_read(loc, path,
              "cannot open group " + object_path(loc, path) + " (damaged, or not a group)");
  return g;
}

Handle open_dataset(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) fail_read(loc, path, "has no dataset " + object_path(loc, path));
  Handle d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT));
  if (!d.valid())
    fail_read(loc, path,
              "cannot open dataset " + object_path(loc, path) + " (damaged, or not a dataset)");
  return d;
}

Handle create_group(hid_t loc, const std::string& name) {
  return checked_write(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), loc,
                       name);
}

std::vector<hsize_t> dims(hid_t dataset) {
  const Handle space(H5Dget_space(dataset));
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space) : 0;
  std::vector<hsize_t> d(std::size_t(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return d;
}

bool is_null_dataspace(hid_t dataset) {
  const Handle space(H5Dget_space(dataset));
  const H5S_class_t c = space.valid() ? H5Sget_simple_extent_type(space) : H5S_NO_CLASS;
  return c != H5S_SIMPLE && c != H5S_SCALAR;
}

std::string format_dims(const std::vector<hsize_t>& d) {
  if (d.empty()) return "[] (scalar)";
  std::string s;
  for (hsize_t k : d) s += "[" + std::to_string(k) + "]";
  return s;
}

// ---- types ---------------------------------------------------------------------------------

ElementType element_type(hid_t dataset) {
  ElementType e;
  const Handle type(H5Dget_type(dataset));
  if (!type.valid()) return e;
  e.size = H5Tget_size(type);
  const H5T_class_t c = H5Tget_class(type);
  if (c == H5T_FLOAT) e.type_class = ElementType::floating;
  if (c == H5T_INTEGER) {
    e.type_class = ElementType::integer;
    e.is_signed = H5Tget_sign(type) == H5T_SGN_2;
  }
  return e;
}

// ---- attributes ----------------------------------------------------------------------------

bool has_attribute(hid_t obj, const std::string& name) { return H5Aexists(obj, name.c_str()) > 0; }

void write_attribute_raw(hid_t obj, const std::string& name, hid_t type,
                         const std::vector<hsize_t>& shape, const void* data) {
  if (has_attribute(obj, name)) check_write(H5Adelete(obj, name.c_str()), obj, "@" + name);
  const Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                                   : H5Screate_simple(int(shape.size()), shape.data(), nullptr));
  const Handle a = checked_write(
      H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), obj, "@" + name);
  check_write(H5Awrite(a, type, data), obj, "@" + name);
}

void write_attribute(hid_t obj, const std::string& name, const std::string& value,
                     StringType type) {
  if (type == StringType::variable) {
    const Handle t = string_type(type, 0);
    const char* raw = value.c_str();
    write_attribute_raw(obj, name, t, {}, &raw);
    return;
  }
  const std::size_t width = string_width({value}, type);
  const Handle t = string_type(type, width);
  write_attribute_raw(obj, name, t, {}, pack({value}, width).data());
}

void write_attribute(hid_t obj, const std::string& name, const char* value, StringType type) {
  write_attribute(obj, name, std::string(value), type);
}

void write_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                     StringType type) {
  const std::vector<hsize_t> shape{hsize_t(values.size())};
  if (type == StringType::variable) {
    std::vector<const char*> raw;
    for (const auto& v : values) raw.push_back(v.c_str());
    const Handle t = string_type(type, 0);
    write_attribute_raw(obj, name, t, shape, raw.data());
    return;
  }
  const std::size_t width = string_width(values, type);
  const Handle t = string_type(type, width);
  write_attribute_raw(obj, name, t, shape, pack(values, width).data());
}

std::optional<std::vector<std::string>> attribute_names(hid_t obj) {
  std::vector<std::string> names;
  const herr_t listed = H5Aiterate2(
      obj, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->emplace_back(name);
        return 0;
      },
      &names);
  if (listed < 0) return std::nullopt;
  return names;
}

Handle open_numeric_attribute(hid_t obj, const std::string& name) {
  if (!has_attribute(obj, name)) return Handle();
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return Handle();
  const Handle type(H5Aget_type(a));
  if (!type.valid() || !is_numeric(type)) return Handle();
  return a;
}

std::size_t value_count(hid_t object) {
  const Handle space(H5Iget_type(object) == H5I_ATTR ? H5Aget_space(object) : H5Dget_space(object));
  const hssize_t n = space.valid() ? H5Sget_simple_extent_npoints(space) : -1;
  if (n < 0) {
    if (H5Iget_type(object) == H5I_ATTR) return 0;
    fail_read(object, "", "cannot read the dataspace of " + object_path(object, "") + " (damaged)");
  }
  if (n > (hssize_t(1) << 34))
    fail_read(
        object, "",
        object_path(object, "") + " holds " + std::to_string(n) + " values, too many to read");
  return std::size_t(n);
}

bool read_attribute_into(hid_t attribute, hid_t mem_type, void* out) {
  return H5Aread(attribute, mem_type, out) >= 0;
}

std::optional<std::vector<std::string>> read_string_attribute_values(hid_t obj,
                                                                     const std::string& name) {
  if (!has_attribute(obj, name)) return std::nullopt;
  const Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  if (!a.valid()) return std::nullopt;
  const Handle type(H5Aget_type(a));
  if (!type.valid() || H5Tget_class(type) != H5T_STRING) return std::nullopt;
  const Handle space(H5Aget_space(a));
  std::vector<std::string> out;
  if (!read_strings(
          type, space, [&](hid_t mem, void* buf) { return H5Aread(a, mem, buf) >= 0; }, out))
    return std::nullopt;
  return out;
}

std::optional<std::string> read_string_attribute(hid_t obj, const std::string& name) {
  auto v = read_string_attribute_values(obj, name);
  if (!v || v->size() != 1) return std::nullopt;
  return (*v)[0];
}

// ---- datasets ------------------------------------------------------------------------------

Handle write_dataset_raw(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type,
                         const std::vector<hsize_t>& shape, const void* data) {
  const Handle space(shape.empty() ? H5Screate(H5S_SCALAR)
                                   : H5Screate_simple(int(shape.size()), shape.data(), nullptr));
  Handle d = checked_write(
      H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), loc,
      name);
  if (H5Sget_simple_extent_npoints(space) > 0)
    check_write(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), loc, name);
  return d;
}

Handle write_dataset(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  std::vector<const char*> raw;
  for (const std::string& s : values) raw.push_back(s.c_str());
  const Handle t = string_type(StringType::variable, 0);
  return write_dataset_raw(loc, name, t, t, {hsize_t(values.size())}, raw.data());
}

Handle write_string_dataset(hid_t loc, const std::string& name, const std::string& value,
                            StringType type) {
  if (type == StringType::variable) {
    const Handle t = string_type(type, 0);
    const char* raw = value.c_str();
    return write_dataset_raw(loc, name, t, t, {}, &raw);
  }
  const std::size_t width = string_width({value}, type);
  const Handle t = string_type(type, width);
  return write_dataset_raw(loc, name, t, t, {}, pack({value}, width).data());
}

Handle create_extensible_dataset(hid_t loc, const std::string& name, hid_t type,
                                 const std::vector<hsize_t>& inner, hsize_t chunk_rows) {
  std::vector<hsize_t> shape{0}, max{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t d : inner) shape.push_back(d), max.push_back(d), chunk.push_back(d);
  const Handle space(H5Screate_simple(int(shape.size()), shape.data(), max.data()));
  const Handle plist(H5Pcreate(H5P_DATASET_CREATE));
  check_write(H5Pset_chunk(plist, int(chunk.size()), chunk.data()), loc, name);
  return checked_write(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, plist, H5P_DEFAULT),
                       loc, name);
}

namespace {

// The dimensions of a dataset that has rows; a WriteError for a scalar or unreadable one.
std::vector<hsize_t> row_dims(hid_t dataset) {
  std::vector<hsize_t> d = dims(dataset);
  if (d.empty())
    throw WriteError(file_name(dataset), object_path(dataset, ""), "it has no rows (a scalar)");
  return d;
}

}  // namespace

void set_rows(hid_t dataset, hsize_t rows) {
  std::vector<hsize_t> d = row_dims(dataset);
  d[0] = rows;
  check_write(H5Dset_extent(dataset, d.data()), dataset, "");
}

void write_row(hid_t dataset, hsize_t row, hid_t mem_type, const void* data) {
  std::vector<hsize_t> count = row_dims(dataset);
  if (row >= count[0])
    throw WriteError(file_name(dataset), object_path(dataset, ""),
                     "it has no row " + std::to_string(row));
  std::vector<hsize_t> start(count.size(), 0);
  start[0] = row, count[0] = 1;
  const Handle file_space(H5Dget_space(dataset));
  const Handle mem_space(H5Screate_simple(int(count.size()), count.data(), nullptr));
  check_write(
      H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
      dataset, "");
  check_write(H5Dwrite(dataset, mem_type, mem_space, file_space, H5P_DEFAULT, data), dataset, "");
}

Handle open_numeric_dataset(hid_t loc, const std::string& path) {
  Handle d = open_dataset(loc, path);
  const Handle type(H5Dget_type(d));
  if (!type.valid() || !is_numeric(type))
    fail_read(loc, path, "dataset " + object_path(loc, path) + " is not numeric");
  return d;
}

void read_into(hid_t dataset, hid_t mem_type, void* out) {
  if (H5Dread(dataset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
    fail_read(dataset, "", "cannot read dataset " + object_path(dataset, "") + " (damaged)");
}

std::size_t row_size(hid_t dataset) {
  const std::vector<hsize_t> d = dims(dataset);
  if (d.empty())
    fail_read(dataset, "", "dataset " + object_path(dataset, "") + " has no rows (a scalar)");
  std::size_t n = 1;
  for (std::size_t k = 1; k < d.size(); ++k) n *= std::size_t(d[k]);
  return n;
}

void read_row_into(hid_t dataset, hsize_t row, hid_t mem_type, void* out) {
  std::vector<hsize_t> count = dims(dataset);
  const std::string name = object_path(dataset, "");
  if (count.empty() || row >= count[0])
    fail_read(dataset, "", "dataset " + name + " has no row " + std::to_string(row));
  std::vector<hsize_t> start(count.size(), 0);
  start[0] = row, count[0] = 1;
  const Handle file_space(H5Dget_space(dataset));
  const Handle mem_space(H5Screate_simple(int(count.size()), count.data(), nullptr));
  if (H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0 ||
      H5Dread(dataset, mem_type, mem_space, file_space, H5P_DEFAULT, out) < 0)
    fail_read(dataset, "", "cannot read row " + std::to_string(row) + " of " + name);
}

bool row_stored(hid_t dataset, hsize_t row) {
  const Handle plist(H5Dget_create_plist(dataset));
  const H5D_layout_t layout = H5Pget_layout(plist);
  if (layout == H5D_COMPACT) return true;
  if (layout != H5D_CHUNKED) {
    H5D_space_status_t status{};
    return H5Dget_space_status(dataset, &status) >= 0 && status == H5D_SPACE_STATUS_ALLOCATED;
  }
  hsize_t chunk[3] = {1, 1, 1};
  const std::vector<hsize_t> d = dims(dataset);
  if (H5Pget_chunk(plist, 3, chunk) != 3 || d.size() != 3 || d[1] == 0) return true;
  auto stored = [&](hsize_t row_chunk) {
    for (hsize_t k = 0; k < d[2]; k += chunk[2]) {
      const hsize_t offset[3] = {row - row % chunk[0], row_chunk * chunk[1], k};
      unsigned filters = 0;
      haddr_t address = HADDR_UNDEF;
      hsize_t size = 0;
      if (H5Dget_chunk_info_by_coord(dataset, offset, &filters, &address, &size) < 0 ||
          address == HADDR_UNDEF)
        return false;
    }
    return true;
  };
  const hsize_t row_chunks = (d[1] + chunk[1] - 1) / chunk[1];
  const hsize_t step = std::max<hsize_t>(1, row_chunks / 4096);
  for (hsize_t c = 0; c < row_chunks; c += step)
    if (!stored(c)) return false;
  return stored(row_chunks - 1);
}

std::vector<unsigned char> read_native_bytes(hid_t dataset) {
  const Handle type(H5Dget_type(dataset));
  const Handle native(type.valid() ? H5Tget_native_type(type, H5T_DIR_ASCEND) : -1);
  if (!native.valid())
    fail_read(dataset, "", "cannot read the type of dataset " + object_path(dataset, ""));
  std::vector<unsigned char> bytes(value_count(dataset) * H5Tget_size(native));
  if (!bytes.empty()) read_into(dataset, native, bytes.data());
  return bytes;
}

std::string read_string_dataset(hid_t loc, const std::string& path) {
  const Handle d = open_dataset(loc, path);
  const Handle type(H5Dget_type(d));
  if (!type.valid() || H5Tget_class(type) != H5T_STRING)
    fail_read(loc, path, "dataset " + object_path(loc, path) + " is not a string");
  const Handle space(H5Dget_space(d));
  std::vector<std::string> out;
  if (!read_strings(
          type, space,
          [&](hid_t mem, void* buf) {
            return H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0;
          },
          out) ||
      out.size() != 1)
    fail_read(loc, path, "cannot read dataset " + object_path(loc, path) + " as one string");
  return out[0];
}

}  // namespace vdwgran::h5
