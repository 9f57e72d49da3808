// The HDF5 layer (h5/h5.hpp): round trips of each helper, errors that name the file and the
// object, no identifier left open when a read or a write throws, files opened without locks.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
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
TEST(H5, FilesAreOpenedWithoutLocks) {
  const std::string path = scratch("locks.h5");
  {
    const Handle f = create_file(path);
    write_dataset(f, "x", std::vector<double>{1, 2});
    const Handle fapl(H5Fget_access_plist(f));
    hbool_t use = true, ignore = false;
    ASSERT_GE(H5Pget_file_locking(fapl, &use, &ignore), 0);
    EXPECT_FALSE(use) << "create_file";
  }
  for (Mode mode : {Mode::read, Mode::write}) {
    const Handle f = open_file(path, mode);
    const Handle fapl(H5Fget_access_plist(f));
    hbool_t use = true, ignore = false;
    ASSERT_GE(H5Pget_file_locking(fapl, &use, &ignore), 0);
    EXPECT_FALSE(use) << (mode == Mode::read ? "read" : "write");
  }

  // Another process holds the file open for writing, with HDF5's exclusive lock: a reader
  // that asks for locks is refused (as on a file system without locks), ours reads it.
  int ready[2], done[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(done), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const char ok = f >= 0 ? '1' : '0';
    (void)!write(ready[1], &ok, 1);
    char go;
    (void)!read(done[0], &go, 1);
    _exit(0);
  }
  char locked = '0';
  ASSERT_EQ(read(ready[0], &locked, 1), 1);
  ASSERT_EQ(locked, '1') << "the child could not open the file";
  {
    const Handle ours = open_file(path, Mode::read);
    EXPECT_EQ(read_dataset<double>(ours, "x"), (std::vector<double>{1, 2}));
  }
  const char* env = std::getenv("HDF5_USE_FILE_LOCKING");
  if (env == nullptr) {
    const Handle with_locks(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    EXPECT_FALSE(with_locks.valid()) << "HDF5's default locks did not see the writer's lock";
  }
  const char go = 'x';
  (void)!write(done[1], &go, 1);
  int status = 0;
  waitpid(child, &status, 0);
}
#endif

}  // namespace
}  // namespace vdwgran::h5
