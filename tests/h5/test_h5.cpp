// The HDF5 layer (h5/h5.hpp): round trips of each helper, errors that name the file and the
// object, no identifier left open when a read or a write throws, files opened without locks.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "h5/h5.hpp"

namespace vdwgran::h5 {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("vdwgran-test-h5-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

// Identifiers HDF5 holds open, of every file.
ssize_t open_ids() { return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL); }

TEST(H5, AttributesRoundTrip) {
  const std::string path = scratch("attributes.h5");
  {
    const Handle f = create_file(path);
    const Handle g = create_group(f, "g");
    write_attribute(g, "double", 2.5);
    write_attribute(g, "int", -7);
    write_attribute(g, "int64", std::int64_t(1) << 40);
    write_attribute(g, "uint64", ~std::uint64_t(0));
    write_attribute(g, "array", std::vector<int>{1, 1});
    write_attribute(g, "padded", "periodic");
    write_attribute(g, "terminated", std::string("none"), StringType::terminated);
    write_attribute(g, "variable", std::string("vdwgran analyze"), StringType::variable);
    write_attribute(g, "empty", "");
    write_attribute(g, "boundary", std::vector<std::string>{"periodic", "periodic", "none"});
    write_attribute(g, "boundary_variable", std::vector<std::string>{"a", "bc"},
                    StringType::variable);
    write_attribute(g, "replaced", 1.0);
    write_attribute(g, "replaced", 2.0);  // replaces, as /parameters@last_step at every commit
  }
  const Handle f = open_file(path, Mode::read);
  const Handle g = open_group(f, "g");
  EXPECT_EQ(read_attribute<double>(g, "double"), 2.5);
  EXPECT_EQ(read_attribute<int>(g, "int"), -7);
  EXPECT_EQ(read_attribute<double>(g, "int"), -7.0);  // converted by HDF5
  EXPECT_EQ(read_attribute<std::int64_t>(g, "int64"), std::int64_t(1) << 40);
  EXPECT_EQ(read_attribute<std::uint64_t>(g, "uint64"), ~std::uint64_t(0));
  EXPECT_EQ(read_attribute_values<int>(g, "array"), (std::vector<int>{1, 1}));
  EXPECT_FALSE(read_attribute<int>(g, "array"));  // not one value
  EXPECT_EQ(read_attribute<double>(g, "replaced"), 2.0);
  EXPECT_FALSE(read_attribute<double>(g, "absent"));
  EXPECT_FALSE(read_attribute<double>(g, "padded"));  // not a number
  EXPECT_EQ(read_string_attribute(g, "padded"), "periodic");
  EXPECT_EQ(read_string_attribute(g, "terminated"), "none");
  EXPECT_EQ(read_string_attribute(g, "variable"), "vdwgran analyze");
  EXPECT_EQ(read_string_attribute(g, "empty"), "");
  EXPECT_FALSE(read_string_attribute(g, "double"));  // not a string
  EXPECT_EQ(read_string_attribute_values(g, "boundary"),
            (std::vector<std::string>{"periodic", "periodic", "none"}));
  EXPECT_EQ(read_string_attribute_values(g, "boundary_variable"),
            (std::vector<std::string>{"a", "bc"}));
  EXPECT_TRUE(has_attribute(g, "double"));
  EXPECT_FALSE(has_attribute(g, "absent"));
  // The stored forms: null-padded "periodic" in exactly 8 bytes; terminated one wider.
  const Handle padded(H5Aopen(g, "padded", H5P_DEFAULT));
  const Handle padded_type(H5Aget_type(padded));
  EXPECT_EQ(H5Tget_size(padded_type), 8u);
  EXPECT_EQ(H5Tget_strpad(padded_type), H5T_STR_NULLPAD);
  const Handle terminated(H5Aopen(g, "terminated", H5P_DEFAULT));
  const Handle terminated_type(H5Aget_type(terminated));
  EXPECT_EQ(H5Tget_size(terminated_type), 5u);
  EXPECT_EQ(H5Tget_strpad(terminated_type), H5T_STR_NULLTERM);
}

TEST(H5, DatasetsRoundTrip) {
  const std::string path = scratch("datasets.h5");
  const std::vector<double> doubles{1.5, -2.0, 3.25, 4.0, 5.0, 6.0};
  const std::vector<int> ints{3, -1, 4};
  const std::vector<std::uint8_t> bytes{0, 1, 255};
  const std::vector<std::uint32_t> ids{7, 0, 4000000000u};
  const std::vector<std::int64_t> steps{0, 1000, std::int64_t(1) << 40};
  std::vector<double> frames(4 * 3 * 3);
  for (std::size_t k = 0; k < frames.size(); ++k) frames[k] = double(k);
  {
    const Handle f = create_file(path, Format::v18);
    const Handle g = create_group(f, "a");
    const Handle sub = create_group(g, "b");
    write_dataset(sub, "doubles", doubles);
    write_dataset(sub, "matrix", doubles, {2, 3});
    write_dataset(sub, "ints", ints);
    write_dataset(sub, "bytes", bytes);
    write_dataset(sub, "ids", ids);
    write_dataset(sub, "steps", steps);
    write_dataset(sub, "empty", std::vector<double>{});
    write_dataset(sub, "frames", frames, {4, 3, 3});
    write_dataset(sub, "labels", std::vector<std::string>{"PC-gas", "cluster"});
    write_string_dataset(sub, "scene", "[particles]\ncount = 10\n");
    write_string_dataset(sub, "scene_variable", "x = 1", StringType::variable);
    const Handle unit = write_dataset(sub, "with_unit", doubles);
    write_attribute(unit, "unit", "m");
  }
  const Handle f = open_file(path, Mode::read);
  EXPECT_TRUE(exists(f, "a/b/doubles"));
  EXPECT_FALSE(exists(f, "a/c/doubles"));
  EXPECT_FALSE(exists(f, "a/b/absent"));
  EXPECT_TRUE(is_group(f, "a/b"));
  EXPECT_FALSE(is_group(f, "a/b/doubles"));
  EXPECT_TRUE(is_dataset(f, "a/b/doubles"));
  EXPECT_FALSE(is_dataset(f, "a/b/absent"));
  EXPECT_EQ(read_dataset<double>(f, "a/b/doubles"), doubles);
  std::vector<hsize_t> shape;
  EXPECT_EQ(read_dataset<double>(f, "a/b/matrix", &shape), doubles);
  EXPECT_EQ(shape, (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(format_dims(shape), "[2][3]");
  EXPECT_EQ(read_dataset<int>(f, "a/b/ints"), ints);
  EXPECT_EQ(read_dataset<double>(f, "a/b/ints"), (std::vector<double>{3, -1, 4}));
  EXPECT_EQ(read_dataset<std::uint8_t>(f, "a/b/bytes"), bytes);
  EXPECT_EQ(read_dataset<std::uint32_t>(f, "a/b/ids"), ids);
  EXPECT_EQ(read_dataset<std::int64_t>(f, "a/b/steps"), steps);
  EXPECT_TRUE(read_dataset<double>(f, "a/b/empty").empty());
  EXPECT_EQ(read_string_dataset(f, "a/b/scene"), "[particles]\ncount = 10\n");
  EXPECT_EQ(read_string_dataset(f, "a/b/scene_variable"), "x = 1");
  const Handle frames_ds = open_dataset(f, "a/b/frames");
  EXPECT_EQ(dims(frames_ds), (std::vector<hsize_t>{4, 3, 3}));
  EXPECT_EQ(read_row<double>(frames_ds, 2),
            std::vector<double>(frames.begin() + 18, frames.begin() + 27));
  EXPECT_THROW(read_row<double>(frames_ds, 4), ReadError);
  const Handle labels = open_dataset(f, "a/b/labels");
  const Handle label_type(H5Dget_type(labels));
  EXPECT_GT(H5Tis_variable_str(label_type), 0);
  EXPECT_EQ(dims(labels), (std::vector<hsize_t>{2}));
  EXPECT_EQ(read_string_attribute(open_dataset(f, "a/b/with_unit"), "unit"), "m");
  EXPECT_EQ(object_path(open_group(f, "a/b"), "doubles"), "/a/b/doubles");
  EXPECT_EQ(object_path(f, "a"), "/a");
  EXPECT_EQ(file_name(labels), path);
}

// The simulator's TOML datasets: HDF5's C string type as it comes (null-terminated) but exactly
// as wide as the text, and read back whole.
TEST(H5, UnterminatedStringsKeepEveryCharacter) {
  const std::string path = scratch("unterminated.h5");
  const std::string toml = "[particles]\ncount = 10";
  {
    const Handle f = create_file(path);
    write_string_dataset(f, "scene", toml, StringType::unterminated);
    write_string_dataset(f, "empty", "", StringType::unterminated);
    write_attribute(f, "hash", std::string("abc"), StringType::unterminated);
  }
  const Handle f = open_file(path, Mode::read);
  EXPECT_EQ(read_string_dataset(f, "scene"), toml);
  EXPECT_EQ(read_string_dataset(f, "empty"), "");
  EXPECT_EQ(read_string_attribute(f, "hash"), "abc");
  const Handle scene = open_dataset(f, "scene");
  const Handle type(H5Dget_type(scene));
  EXPECT_EQ(H5Tget_size(type), toml.size());
  EXPECT_EQ(H5Tget_strpad(type), H5T_STR_NULLTERM);
  EXPECT_EQ(H5Tget_cset(type), H5T_CSET_ASCII);
  const Handle empty = open_dataset(f, "empty");
  const Handle empty_type(H5Dget_type(empty));
  EXPECT_EQ(H5Tget_size(empty_type), 1u);  // HDF5 has no zero-width strings
}

// An H5MD time series as the simulator grows it: rows appended one by one, cut back on resume.
TEST(H5, ExtensibleDatasetsGrowShrinkAndTellUnwrittenRows) {
  const std::string path = scratch("extensible.h5");
  const std::vector<double> row0{1, 2, 3, 4, 5, 6}, row1{-1, -2, -3, -4, -5, -6};
  {
    const Handle f = create_file(path, Format::v18);
    const Handle value = create_extensible_dataset(f, "value", native_type<double>(), {2, 3}, 1);
    const Handle step = create_extensible_dataset(f, "step", native_type<std::int64_t>(), {}, 4096);
    EXPECT_EQ(dims(value), (std::vector<hsize_t>{0, 2, 3}));
    for (std::int64_t k = 0; k < 3; ++k) {
      set_rows(step, hsize_t(k + 1));
      write_row(step, hsize_t(k), native_type<std::int64_t>(), &k);
    }
    set_rows(value, 2);
    write_row(value, 0, native_type<double>(), row0.data());
    write_row(value, 1, native_type<double>(), row1.data());
    set_rows(value, 3);  // declared, never written
    EXPECT_THROW(write_row(value, 3, native_type<double>(), row0.data()), WriteError);
    const Handle plist(H5Dget_create_plist(value));
    hsize_t chunk[3] = {0, 0, 0};
    EXPECT_EQ(H5Pget_chunk(plist, 3, chunk), 3);
    EXPECT_EQ(chunk[0], 1u);
    EXPECT_EQ(chunk[1], 2u);
    EXPECT_EQ(chunk[2], 3u);
    const Handle space(H5Dget_space(value));
    hsize_t max[3] = {0, 0, 0};
    H5Sget_simple_extent_dims(space, nullptr, max);
    EXPECT_EQ(max[0], H5S_UNLIMITED);
    flush(f);
  }
  {
    const Handle f = open_file(path, Mode::read);
    const Handle value = open_dataset(f, "value");
    EXPECT_EQ(dims(value), (std::vector<hsize_t>{3, 2, 3}));
    EXPECT_TRUE(row_stored(value, 0));
    EXPECT_TRUE(row_stored(value, 1));
    EXPECT_FALSE(row_stored(value, 2));
    EXPECT_EQ(read_row<double>(value, 1), row1);
    EXPECT_EQ(read_dataset<std::int64_t>(f, "step"), (std::vector<std::int64_t>{0, 1, 2}));
    // The stored bytes in their native form: the int64 steps as they are in memory.
    const std::vector<std::int64_t> steps{0, 1, 2};
    const std::vector<unsigned char> bytes = read_native_bytes(open_dataset(f, "step"));
    ASSERT_EQ(bytes.size(), steps.size() * sizeof(std::int64_t));
    EXPECT_EQ(std::memcmp(bytes.data(), steps.data(), bytes.size()), 0);
  }
  {
    Handle f = open_file(path, Mode::write);
    set_rows(open_dataset(f, "value"), 1);
    set_rows(open_dataset(f, "step"), 0);
    close_file(f);
    EXPECT_FALSE(f.valid());
  }
  const Handle f = open_file(path, Mode::read);
  EXPECT_EQ(dims(open_dataset(f, "value")), (std::vector<hsize_t>{1, 2, 3}));
  EXPECT_EQ(read_row<double>(open_dataset(f, "value"), 0), row0);
  EXPECT_TRUE(read_dataset<std::int64_t>(f, "step").empty());
}

// A contiguous dataset is stored whole or not at all: HDF5 allocates it at the first write.
TEST(H5, ContiguousRowsAreStoredOnceWritten) {
  const std::string path = scratch("contiguous.h5");
  {
    const Handle f = create_file(path);
    write_dataset(f, "written", std::vector<double>(6, 1.0), {2, 3});
    const hsize_t shape[2] = {2, 3};
    const Handle space(H5Screate_simple(2, shape, nullptr));
    const Handle declared(
        H5Dcreate2(f, "declared", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(declared.valid());
  }
  const Handle f = open_file(path, Mode::read);
  EXPECT_TRUE(row_stored(open_dataset(f, "written"), 0));
  EXPECT_FALSE(row_stored(open_dataset(f, "declared"), 0));
}

TEST(H5, ObjectsAttributeNamesAndElementTypes) {
  const std::string path = scratch("objects.h5");
  {
    const Handle f = create_file(path);
    const Handle g = create_group(f, "derived");
    write_attribute(g, "mass", 1.0);
    write_attribute(g, "diameter", 2.0);
    write_attribute(g, "amplitude_d", 0.5);
    write_dataset(f, "bytes", std::vector<std::uint8_t>{1, 2});
    write_dataset(f, "chars", std::vector<std::int8_t>{-1, 2});
    write_dataset(f, "ints", std::vector<std::int32_t>{-1, 2});
    write_dataset(f, "ids", std::vector<std::uint32_t>{1, 2});
    write_dataset(f, "reals", std::vector<float>{1, 2});
    write_dataset(f, "labels", std::vector<std::string>{"a"});
    const Handle null_space(H5Screate(H5S_NULL));
    const Handle null_ds(H5Dcreate2(f, "null", H5T_NATIVE_DOUBLE, null_space, H5P_DEFAULT,
                                    H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(null_ds.valid());
  }
  const Handle f = open_file(path, Mode::read);
  EXPECT_EQ(attribute_names(open_group(f, "derived")),
            (std::vector<std::string>{"amplitude_d", "diameter", "mass"}));
  EXPECT_EQ(attribute_names(f), std::vector<std::string>{});
  EXPECT_FALSE(try_open(f, "absent").valid());
  EXPECT_FALSE(try_open(f, "derived/absent/deeper").valid());
  EXPECT_TRUE(try_open(f, "derived").valid());
  EXPECT_TRUE(try_open(f, "ints").valid());
  EXPECT_TRUE(is_null_dataspace(open_dataset(f, "null")));
  EXPECT_FALSE(is_null_dataspace(open_dataset(f, "ints")));
  struct Expected {
    const char* name;
    ElementType::Class type_class;
    std::size_t size;
    bool is_signed;
  };
  for (const Expected& e : {Expected{"bytes", ElementType::integer, 1, false},
                            Expected{"chars", ElementType::integer, 1, true},
                            Expected{"ints", ElementType::integer, 4, true},
                            Expected{"ids", ElementType::integer, 4, false},
                            Expected{"reals", ElementType::floating, 4, true}}) {
    const ElementType t = element_type(open_dataset(f, e.name));
    EXPECT_EQ(t.type_class, e.type_class) << e.name;
    EXPECT_EQ(t.size, e.size) << e.name;
    if (e.type_class == ElementType::integer) {
      EXPECT_EQ(t.is_signed, e.is_signed) << e.name;
    }
  }
  EXPECT_EQ(element_type(open_dataset(f, "labels")).type_class, ElementType::other);
}

TEST(H5, MissingDatasetNamesTheFileAndTheDataset) {
  const std::string path = scratch("missing.h5");
  {
    const Handle f = create_file(path);
    create_group(f, "particles");
  }
  const Handle f = open_file(path, Mode::read);
  try {
    read_dataset<double>(f, "particles/position");
    FAIL() << "no ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.file, path);
    EXPECT_EQ(e.object, "/particles/position");
    EXPECT_EQ(std::string(e.what()), path + ": has no dataset /particles/position");
  }
  // A ReadError is an InputError: exit status 2 in the CLI.
  EXPECT_THROW(open_group(f, "absent"), InputError);
  EXPECT_THROW(open_file(scratch("does-not-exist.h5"), Mode::read), ReadError);
  EXPECT_EQ(probe(scratch("does-not-exist.h5")), Probe::unreadable);
  EXPECT_EQ(probe(path), Probe::hdf5);
}

TEST(H5, NothingStaysOpenWhenAReadOrAWriteThrows) {
  const std::string path = scratch("throws.h5");
  {
    const Handle f = create_file(path);
    write_string_dataset(f, "text", "not numbers");
    write_dataset(f, "numbers", std::vector<double>{1, 2, 3});
  }
  const ssize_t before = open_ids();
  {
    const Handle f = open_file(path, Mode::read);
    const ssize_t with_file = H5Fget_obj_count(f, H5F_OBJ_ALL);
    EXPECT_EQ(with_file, 1);  // the file itself
    // Throws after opening the dataset and its type.
    EXPECT_THROW(read_dataset<double>(f, "text"), ReadError);
    EXPECT_THROW(read_string_dataset(f, "numbers"), ReadError);
    EXPECT_THROW(read_row<double>(open_dataset(f, "numbers"), 7), ReadError);
    EXPECT_EQ(H5Fget_obj_count(f, H5F_OBJ_ALL), with_file);
    // Writes into a file opened read-only fail, naming the file and the object.
    try {
      write_attribute(f, "unit", "m");
      FAIL() << "no WriteError";
    } catch (const WriteError& e) {
      EXPECT_EQ(e.file, path);
      EXPECT_EQ(e.object, "/@unit");
      EXPECT_NE(std::string(e.what()).find("cannot write " + path), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_dataset(f, "more", std::vector<double>{1}), OutputError);
    EXPECT_THROW(create_group(f, "group"), WriteError);
    EXPECT_THROW(set_rows(open_dataset(f, "numbers"), 5), WriteError);
    EXPECT_THROW(write_row(open_dataset(f, "numbers"), 0, native_type<double>(), "x"), WriteError);
    EXPECT_EQ(H5Fget_obj_count(f, H5F_OBJ_ALL), with_file);
  }
  EXPECT_EQ(open_ids(), before);
  // A file that cannot be created: an OutputError naming it.
  try {
    create_file(scratch("no-such-directory/x.h5"));
    FAIL() << "no OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create " + scratch("no-such-directory/x.h5")),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(open_ids(), before);
}

TEST(H5, HandlesMoveAndCloseOnce) {
  const std::string path = scratch("handles.h5");
  const ssize_t before = open_ids();
  {
    Handle f = create_file(path);
    Handle g = create_group(f, "g");
    Handle moved = std::move(g);
    EXPECT_FALSE(g.valid());
    EXPECT_TRUE(moved.valid());
    g = std::move(moved);
    EXPECT_TRUE(g.valid());
    EXPECT_EQ(g.close(), 0);
    EXPECT_FALSE(g.valid());
    EXPECT_EQ(g.close(), 0);  // closing twice is a no-op
  }
  EXPECT_EQ(open_ids(), before);
}

#if H5_VERSION_GE(1, 10, 7)
// HDF5 locks a file with flock(); on Lustre and NFS that call fails, and so would every open
// that asks for it. Here the lock is held by another descriptor (flock locks conflict across
// descriptors, even within a process): an open that took a lock would be refused, as HDF5's
// default open is, while ours read, write and re-create the file.
TEST(H5, FilesAreOpenedWithoutLocks) {
  const std::string path = scratch("locks.h5");
  {
    const Handle f = create_file(path);
    write_dataset(f, "x", std::vector<double>{1, 2});
  }
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  if (std::getenv("HDF5_USE_FILE_LOCKING") == nullptr) {
    const Handle with_locks(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    EXPECT_FALSE(with_locks.valid()) << "HDF5's default open did not see the lock";
  }
  {
    const Handle f = open_file(path, Mode::read);
    EXPECT_EQ(read_dataset<double>(f, "x"), (std::vector<double>{1, 2}));
  }
  {
    const Handle f = open_file(path, Mode::write);
    write_attribute(f, "written", 1);
  }
  EXPECT_TRUE(try_open_file(path, Mode::read).valid());
  {
    const Handle f = create_file(path, Format::v18);
    write_dataset(f, "y", std::vector<double>{3});
  }
  EXPECT_EQ(read_dataset<double>(open_file(path, Mode::read), "y"), (std::vector<double>{3}));
  ::close(fd);
}
#endif

}  // namespace
}  // namespace vdwgran::h5
