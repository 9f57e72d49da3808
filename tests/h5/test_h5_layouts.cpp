// The readers and writers of the file layouts (sim/hdf5_io.cpp, analysis/h5md_io.cpp,
// export/trajectory_input.cpp) leave no HDF5 identifier open when they refuse a file: each
// refusal below is thrown with the file and some of its groups and datasets open, and names
// the file. The damage is done with HDF5's own calls, on copies of a fresh run's files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "analysis/h5md_io.hpp"
#include "export/trajectory_input.hpp"
#include "h5/h5.hpp"
#include "sim/error.hpp"
#include "sim/hdf5_io.hpp"
#include "sim/run.hpp"
#include "sim/scene.hpp"

namespace vdwgran {
namespace {

namespace fs = std::filesystem;

const char* kSmall =
    "[particles]\ncount = 50\n[box]\nsize_d = [8.0, 8.0, 8.0]\n[run]\nsteps = 200\n"
    "thermo_every = 50\nsnapshot_every = 100\ncheckpoint_every = 100\n";

// Files, groups, datasets, named types and attributes open in this process.
ssize_t open_ids() { return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL); }

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("vdwgran-test-h5-layouts-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// A finished run: traj.h5 (three frames) and checkpoint.h5.
const fs::path& run_directory() {
  static const fs::path dir = [] {
    const fs::path d = scratch() / "run";
    RunOptions o;
    o.directory = d.string();
    o.progress = false;
    run_in_directory(parse_scene_text(kSmall, "<test>", {}), o);
    return d;
  }();
  return dir;
}

// A copy of one of the run's files, damaged by `damage` (given the file opened for writing).
template <class Damage>
std::string damaged_copy(const std::string& name, const std::string& copy, Damage damage) {
  const fs::path to = scratch() / copy;
  fs::copy_file(run_directory() / name, to, fs::copy_options::overwrite_existing);
  h5::Handle f = h5::open_file(to.string(), h5::Mode::write);
  damage(f);
  h5::close_file(f);
  return to.string();
}

// Runs `refuse`, which must throw E naming `path`, and checks nothing was left open.
template <class E, class Refuse>
void expect_refused_cleanly(const std::string& path, const std::string& words, Refuse refuse) {
  const ssize_t before = open_ids();
  try {
    refuse();
    ADD_FAILURE() << "not refused: " << path;
  } catch (const E& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
  }
  EXPECT_EQ(open_ids(), before) << path;
}

TEST(Layouts, TheRunFilesAreReadable) {
  const ssize_t before = open_ids();
  const std::string traj = (run_directory() / "traj.h5").string();
  EXPECT_EQ(trajectory_progress(traj), std::make_pair(200L, true));
  EXPECT_EQ(trajectory_fingerprint(traj).at("particles/all/position").steps,
            (std::vector<long>{0, 100, 200}));
  EXPECT_EQ(read_checkpoint_file((run_directory() / "checkpoint.h5").string()).state.step, 200);
  analysis::H5mdReader reader(traj);
  EXPECT_EQ(reader.positions(2).size(), 50u * 3);
  exporting::TrajectoryInput input(traj);
  EXPECT_EQ(input.frame(1).velocity.size(), 50u * 3);
  EXPECT_GT(open_ids(), before);  // the two readers hold the file
}

TEST(Layouts, ResumeOfATrajectoryWithoutASeries) {
  const std::string path = damaged_copy("traj.h5", "no_contacts.h5", [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "observables/contacts", H5P_DEFAULT), 0);
  });
  expect_refused_cleanly<InputError>(path, "lacks a series",
                                     [&] { TrajectoryWriter::resume(path, 100); });
  fs::remove(path + ".part");
}

TEST(Layouts, ResumeOfATrajectoryWithRowsOfAnotherShape) {
  // Velocity rows of 49 particles beside position rows of 50.
  const std::string path = damaged_copy("traj.h5", "short_velocity.h5", [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "particles/all/velocity/value", H5P_DEFAULT), 0);
    const h5::Handle g = h5::open_group(f, "particles/all/velocity");
    h5::create_extensible_dataset(g, "value", h5::native_type<double>(), {49, 3}, 1);
  });
  expect_refused_cleanly<InputError>(path, "lacks a series",
                                     [&] { TrajectoryWriter::resume(path, 100); });
  fs::remove(path + ".part");
}

TEST(Layouts, CheckpointWithoutAnArray) {
  const std::string path = damaged_copy("checkpoint.h5", "no_touching.h5", [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "neighbours/touching", H5P_DEFAULT), 0);
  });
  expect_refused_cleanly<InputError>(path, "neighbours/touching",
                                     [&] { read_checkpoint_file(path); });
}

TEST(Layouts, AnalysisOfATrajectoryWithoutEdges) {
  const std::string path = damaged_copy("traj.h5", "no_edges.h5", [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "particles/all/box/edges", H5P_DEFAULT), 0);
  });
  expect_refused_cleanly<InputError>(path, "box/edges", [&] { analysis::H5mdReader reader(path); });
}

TEST(Layouts, AnalysisOfAFrameNeverWritten) {
  const std::string path = damaged_copy("traj.h5", "declared_frame.h5", [](hid_t f) {
    h5::set_rows(h5::open_dataset(f, "particles/all/position/value"), 4);
    h5::set_rows(h5::open_dataset(f, "particles/all/position/step"), 4);
    h5::set_rows(h5::open_dataset(f, "particles/all/position/time"), 4);
  });
  const analysis::H5mdReader reader(path);
  expect_refused_cleanly<InputError>(path, "never written", [&] { reader.positions(3); });
}

TEST(Layouts, ExportOfATrajectoryWithoutBoundary) {
  const std::string path = damaged_copy("traj.h5", "no_boundary.h5", [](hid_t f) {
    ASSERT_GE(H5Adelete_by_name(f, "particles/all/box", "boundary", H5P_DEFAULT), 0);
  });
  expect_refused_cleanly<InputError>(path, "boundary",
                                     [&] { exporting::TrajectoryInput input(path); });
}

TEST(Layouts, TrajectoryThatCannotBeCreated) {
  const std::string path = (scratch() / "no-such-directory" / "traj.h5").string();
  TrajectoryHeader h;
  h.n_particles = 1;
  h.box[0] = h.box[1] = h.box[2] = 1e-5;
  h.diameter = 1e-6, h.mass = 1e-15;
  expect_refused_cleanly<OutputError>(path, "cannot create", [&] { TrajectoryWriter w(path, h); });
}

}  // namespace
}  // namespace vdwgran
