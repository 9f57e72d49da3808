// The HDF5 layer shared by sim/, analysis/, export/ and the tests: identifiers that close
// themselves, files opened without HDF5's file locks, typed attributes and datasets, and one
// error path. The file layouts stay with their owners (sim/hdf5_io.cpp: traj.h5 and
// checkpoint.h5; analysis/h5md_io.cpp: the H5MD reader and analysis.h5;
// export/trajectory_input.cpp); this holds only the plumbing they share.
//
// Errors: a failed read is a ReadError (an InputError: exit status 2), a failed write a
// WriteError (an OutputError: exit status 2); each carries the file and the object's path in
// it (a file that cannot be created or closed: an OutputError naming it). Reads of things that
// may legitimately be absent return std::optional or an invalid Handle instead.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/error.hpp"

namespace vdwgran::h5 {

// Message: "FILE: WHAT" (WHAT names the object).
struct ReadError : InputError {
  ReadError(const std::string& file, const std::string& object, const std::string& what);
  std::string file, object;
};

// Message: "cannot write FILE (OBJECT): REASON", the reason being the system's where HDF5 has
// it ("No space left on device", "File too large").
struct WriteError : OutputError {
  WriteError(const std::string& file, const std::string& object, const std::string& reason);
  std::string file, object;
};

// Owns one HDF5 identifier (file, group, dataset, attribute, datatype, dataspace, property
// list) and closes it with the matching call. Converts to hid_t, which the helpers below take
// (a predefined type such as native_type<double>() is an hid_t that is never closed).
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; the status says whether it succeeded (for a file: every byte written).
  herr_t close();

 private:
  hid_t id_ = -1;
};

// ---- errors ------------------------------------------------------------------------------

// Silences HDF5's printing of its error stack (failures become the exceptions here) and turns
// off its clean-up at exit: HDF5 1.10 crashes there (H5F__close_cb) when a file failed to
// close (a full disk), turning exit status 2 into a segfault. Every file is closed explicitly
// before it is renamed, so the clean-up has nothing to do. Called by every open and create.
void quiet();

// Why the last HDF5 call failed: the system's reason where HDF5's error stack has one, else
// the innermost description. Read it before any other HDF5 call, which clears the stack.
std::string reason();

// The name of the file holding obj, as it was opened ("" when obj is not valid).
std::string file_name(hid_t obj);

// The path of `name` below loc ("/particles/all/box"; name may be "" for loc itself).
std::string object_path(hid_t loc, const std::string& name);

[[noreturn]] void fail_read(hid_t loc, const std::string& name, const std::string& what);
// Throws a WriteError naming loc's file and the object, with reason() (so call it right
// after the failed call).
[[noreturn]] void fail_write(hid_t loc, const std::string& name);
// status, or a WriteError when it is negative.
herr_t check_write(herr_t status, hid_t loc, const std::string& name);

// ---- files ---------------------------------------------------------------------------------

enum class Mode { read, write };
// The library's default (the oldest format that holds the objects), or HDF5 file format
// version 2 (superblock 2, the 1.8 object formats: what H5MD recommends).
enum class Format { default_format, v18 };
enum class Probe { unreadable, not_hdf5, hdf5 };

// What PATH is: missing or unreadable, readable but not HDF5, or HDF5.
Probe probe(const std::string& path);
// Opens PATH without HDF5's file locks: they fail on some cluster file systems (Lustre, NFS),
// and a run directory has one writer anyway. try_open_file returns an invalid handle when
// HDF5 cannot open it; open_file throws a ReadError naming the file.
Handle try_open_file(const std::string& path, Mode mode);
Handle open_file(const std::string& path, Mode mode);
// Creates (truncates) PATH without file locks; OutputError "cannot create PATH: reason".
Handle create_file(const std::string& path, Format format = Format::default_format);
// Writes what HDF5 holds of the file to it; WriteError naming the file.
void flush(hid_t file);
// Closes the file, the only way to know that every byte reached it: OutputError "cannot write
// PATH (closing it failed: reason)".
void close_file(Handle& file);

// ---- objects -------------------------------------------------------------------------------

// Whether every component of the relative path exists below loc. A link HDF5 cannot read
// (damaged metadata) is a ReadError, not an absence.
bool exists(hid_t loc, const std::string& path);
bool is_group(hid_t loc, const std::string& path);
bool is_dataset(hid_t loc, const std::string& path);
// The group or dataset at path; an invalid handle when it is missing, damaged or cannot be
// opened, for callers with their own words for that ("not a vdwgran trajectory").
Handle try_open(hid_t loc, const std::string& path);
// ReadError when path is missing or cannot be opened.
Handle open_object(hid_t loc, const std::string& path);
Handle open_group(hid_t loc, const std::string& path);
Handle open_dataset(hid_t loc, const std::string& path);
// WriteError when it cannot be created.
Handle create_group(hid_t loc, const std::string& name);
// The dimensions of a dataset's dataspace; {} for a scalar or null one.
std::vector<hsize_t> dims(hid_t dataset);
// Whether the dataspace is null (no values, not even a scalar), or unreadable.
bool is_null_dataspace(hid_t dataset);
// "[3][2]", or "[] (scalar)".
std::string format_dims(const std::vector<hsize_t>& dims);

// ---- types ---------------------------------------------------------------------------------

// The native HDF5 type of a C++ number (memory and file alike).
template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, float>)
    return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return H5T_NATIVE_INT8;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5T_NATIVE_UINT8;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else
    static_assert(sizeof(T) == 0, "no HDF5 type for this C++ type");
}

// What a dataset's elements are, for a reader that only describes them (an XDMF sidecar).
struct ElementType {
  enum Class { integer, floating, other } type_class = other;
  std::size_t size = 0;  // bytes
  bool is_signed = false;
};
ElementType element_type(hid_t dataset);

// How strings are stored, all fixed-length but the last:
// - padded: exactly as wide as the longest and null-padded ("periodic" in 8 bytes: the
//   simulator's attributes);
// - unterminated: exactly as wide as the value, marked null-terminated (HDF5's C string type
//   as it comes) but without room for the terminator (the simulator's TOML datasets);
// - terminated: null-terminated C strings, one byte wider than the longest;
// - variable: variable-length UTF-8 (analysis.h5).
enum class StringType { padded, unterminated, terminated, variable };

// ---- attributes ----------------------------------------------------------------------------
// The writers replace an attribute of the same name.

bool has_attribute(hid_t obj, const std::string& name);
void write_attribute_raw(hid_t obj, const std::string& name, hid_t type,
                         const std::vector<hsize_t>& dims, const void* data);
template <class T>
void write_attribute(hid_t obj, const std::string& name, T value) {
  write_attribute_raw(obj, name, native_type<T>(), {}, &value);
}
// A small array, [n].
template <class T>
void write_attribute(hid_t obj, const std::string& name, const std::vector<T>& values) {
  write_attribute_raw(obj, name, native_type<T>(), {hsize_t(values.size())}, values.data());
}
// A scalar string attribute.
void write_attribute(hid_t obj, const std::string& name, const std::string& value,
                     StringType type = StringType::padded);
void write_attribute(hid_t obj, const std::string& name, const char* value,
                     StringType type = StringType::padded);
// An array of strings, [n].
void write_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                     StringType type = StringType::padded);

// The names of obj's attributes in name order; nullopt when HDF5 cannot list them (damaged).
std::optional<std::vector<std::string>> attribute_names(hid_t obj);

// A numeric attribute (any integer or float type), open for reading; an invalid handle when
// it is absent or not numeric.
Handle open_numeric_attribute(hid_t obj, const std::string& name);
// Its number of values, and a read of all of them converted to mem_type (false on failure).
std::size_t value_count(hid_t attribute_or_dataset);
bool read_attribute_into(hid_t attribute, hid_t mem_type, void* out);

// The values of a numeric attribute (scalar or array) converted to T; nullopt when it is
// absent, not numeric, empty or unreadable.
template <class T>
std::optional<std::vector<T>> read_attribute_values(hid_t obj, const std::string& name) {
  const Handle a = open_numeric_attribute(obj, name);
  if (!a.valid()) return std::nullopt;
  std::vector<T> v(value_count(a));
  if (v.empty() || !read_attribute_into(a, native_type<T>(), v.data())) return std::nullopt;
  return v;
}
// A numeric attribute of exactly one value.
template <class T>
std::optional<T> read_attribute(hid_t obj, const std::string& name) {
  const auto v = read_attribute_values<T>(obj, name);
  if (!v || v->size() != 1) return std::nullopt;
  return (*v)[0];
}
// The strings of a string attribute (fixed- or variable-length, scalar or array); nullopt
// when it is absent, not a string or unreadable.
std::optional<std::vector<std::string>> read_string_attribute_values(hid_t obj,
                                                                     const std::string& name);
// A string attribute of exactly one value.
std::optional<std::string> read_string_attribute(hid_t obj, const std::string& name);

// ---- datasets ------------------------------------------------------------------------------

// A contiguous dataset of the given dimensions ({} for a scalar) and file type.
Handle write_dataset_raw(hid_t loc, const std::string& name, hid_t mem_type, hid_t file_type,
                         const std::vector<hsize_t>& dims, const void* data);
// values as [values.size()], or as dims (their product must be values.size()).
template <class T>
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<T>& values,
                     std::vector<hsize_t> dims = {}) {
  if (dims.empty()) dims = {hsize_t(values.size())};
  return write_dataset_raw(loc, name, native_type<T>(), native_type<T>(), dims, values.data());
}
// Strings as [n], variable-length UTF-8.
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<std::string>& values);
// One string, scalar.
Handle write_string_dataset(hid_t loc, const std::string& name, const std::string& value,
                            StringType type = StringType::padded);

// An extensible dataset [rows][inner...], zero rows to begin with, chunked by chunk_rows rows
// (an H5MD time series' step, time or value); WriteError when it cannot be created.
Handle create_extensible_dataset(hid_t loc, const std::string& name, hid_t type,
                                 const std::vector<hsize_t>& inner, hsize_t chunk_rows);
// Grows or shrinks the dataset to `rows` rows; WriteError when HDF5 cannot.
void set_rows(hid_t dataset, hsize_t rows);
// Writes row `row` (an existing one) from data of mem_type; WriteError when it fails.
void write_row(hid_t dataset, hsize_t row, hid_t mem_type, const void* data);

// A numeric dataset (any integer or float type), open for reading: ReadError naming the file
// and the dataset when it is missing, cannot be opened or is not numeric.
Handle open_numeric_dataset(hid_t loc, const std::string& path);
// All values of a dataset converted to mem_type into out (value_count of them; at most 2^34):
// ReadError when the read fails.
void read_into(hid_t dataset, hid_t mem_type, void* out);
// The values of one row of a dataset [rows][...] (a frame of [frames][N][3]), and a read of
// them: ReadError when the row is not there or the read fails.
std::size_t row_size(hid_t dataset);
void read_row_into(hid_t dataset, hsize_t row, hid_t mem_type, void* out);

// Whether HDF5 holds stored data for row `row` of a chunked [rows][n][k] dataset: a row that
// was declared (the dataset extended) but never written reads as the fill value (zeros, which
// would pass for particles piled at the origin). It looks up every chunk of the row, or 4096
// of them spread over it and the last. True for other shapes and for compact data; for
// contiguous data, whether HDF5 allocated it.
bool row_stored(hid_t dataset, hsize_t row);
// All values in the native form of the stored type, as bytes (to hash what is stored,
// whatever its type); ReadError when the read fails.
std::vector<unsigned char> read_native_bytes(hid_t dataset);

// All values of an open dataset, converted to T.
template <class T>
std::vector<T> read_all(hid_t dataset) {
  std::vector<T> out(value_count(dataset));
  if (!out.empty()) read_into(dataset, native_type<T>(), out.data());
  return out;
}
// A whole numeric dataset converted to T, and its dimensions.
template <class T>
std::vector<T> read_dataset(hid_t loc, const std::string& path,
                            std::vector<hsize_t>* shape = nullptr) {
  const Handle d = open_numeric_dataset(loc, path);
  if (shape != nullptr) *shape = dims(d);
  return read_all<T>(d);
}
// Row `row` of a numeric dataset, converted to T.
template <class T>
std::vector<T> read_row(hid_t dataset, hsize_t row) {
  std::vector<T> out(row_size(dataset));
  read_row_into(dataset, row, native_type<T>(), out.data());
  return out;
}
// A scalar string dataset (fixed- or variable-length).
std::string read_string_dataset(hid_t loc, const std::string& path);

}  // namespace vdwgran::h5
