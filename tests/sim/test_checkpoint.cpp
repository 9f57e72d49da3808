// Checkpoints: capture/restore gives the same bits; the file round-trips; a damaged file or a
// different scene is refused; a run stopped at random steps and resumed, any number of times
// and with any thread count, ends in the same state and the same trajectory as one that ran
// through; what a kill leaves behind (half files, a trajectory ahead of its checkpoint) resumes.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "sim/checkpoint.hpp"
#include "sim/error.hpp"
#include "sim/hdf5_io.hpp"
#include "sim/run.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {
namespace fs = std::filesystem;

// 600 particles with the shifted vdW law: clusters form, the list is rebuilt every ~100 steps.
const char* kGas =
    "[particles]\ncount = 600\n[box]\nsize_d = [20.0, 10.0, 12.0]\n[drive]\namplitude_d = 0.45\n"
    "[run]\nseed = 5\nsteps = 3000\nthermo_every = 100\nsnapshot_every = 500\ncheckpoint_every = "
    "700\n";

fs::path scratch(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("vdwgran-test-checkpoint-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

// Every number the next step reads, compared bit for bit.
void expect_same_state(const Simulation& a, const Simulation& b) {
  const State &s = a.state(), &t = b.state();
  ASSERT_EQ(s.step, t.step);
  EXPECT_EQ(s.id, t.id);
  for (auto m : {&State::x, &State::y, &State::z, &State::vx, &State::vy, &State::vz, &State::fx,
                 &State::fy, &State::fz})
    EXPECT_EQ(0, std::memcmp((s.*m).data(), (t.*m).data(), s.size() * sizeof(double)));
  EXPECT_EQ(s.wall_touching, t.wall_touching);
  EXPECT_EQ(0, std::memcmp(&s.books, &t.books, sizeof(Books)));
  EXPECT_EQ(a.neighbours().contact_states(), b.neighbours().contact_states());
  EXPECT_EQ(a.neighbours().builds(), b.neighbours().builds());
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

void advance(Simulation& sim, long to) {
  while (sim.state().step < to) sim.step((sim.state().step + 1) % 100 == 0);
}

TEST(Checkpoint, RestoreContinuesWithTheSameBits) {
  const Scene scene = test::scene(kGas);
  Simulation through(scene);
  advance(through, 1500);
  // Step 0, a thermo step, odd steps, and the steps just before and after a list rebuild.
  std::vector<long> at = {0, 1, 100, 137, 999};
  {
    Simulation probe(scene);
    long builds = probe.neighbours().builds();
    while (probe.neighbours().builds() == builds) probe.step(false);
    at.push_back(probe.state().step), at.push_back(probe.state().step - 1);
  }
  for (long k : at) {
    SCOPED_TRACE("checkpoint at step " + std::to_string(k));
    Simulation first(scene);
    advance(first, k);
    Simulation resumed = restore(capture(first, scene), scene, "<memory>");
    expect_same_state(first, resumed);
    advance(resumed, 1500);
    expect_same_state(through, resumed);
    // The observables after a resume: the next thermo step evaluates the energies.
    EXPECT_EQ(through.thermo().balance_residual, resumed.thermo().balance_residual);
    EXPECT_EQ(through.thermo().vdw_energy, resumed.thermo().vdw_energy);
  }
}

TEST(Checkpoint, FileRoundTripsBitForBit) {
  const Scene scene = test::scene(kGas);
  Simulation sim(scene);
  advance(sim, 333);
  const fs::path file = scratch("roundtrip") / "checkpoint.h5";
  fs::create_directories(file.parent_path());
  const Checkpoint c = capture(sim, scene);
  write_checkpoint_file(file.string(), c);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  const Checkpoint back = read_checkpoint_file(file.string());
  EXPECT_EQ(back.content_hash, c.content_hash);
  EXPECT_EQ(checkpoint_content_hash(back), c.content_hash);
  EXPECT_EQ(back.scene_canonical, scene.canonical_json());
  Simulation resumed = restore(back, scene, file.string());
  expect_same_state(sim, resumed);
}

// Every per-particle field of the state (kParticleFields) is in the file, read back bit for
// bit, and in the content hash.
TEST(Checkpoint, EveryParticleFieldIsStoredAndHashed) {
  const Scene scene = test::scene(kGas);
  Simulation sim(scene);
  advance(sim, 120);
  const fs::path file = scratch("fields") / "checkpoint.h5";
  fs::create_directories(file.parent_path());
  const Checkpoint c = capture(sim, scene);
  write_checkpoint_file(file.string(), c);
  const Checkpoint back = read_checkpoint_file(file.string());
  for (const ParticleField& p : kParticleFields) {
    EXPECT_EQ(back.state.*p.array, c.state.*p.array) << p.name;
    Checkpoint changed = c;
    double& v = (changed.state.*p.array)[1];
    v = std::nextafter(v, 1.0);
    EXPECT_NE(checkpoint_content_hash(changed), c.content_hash) << p.name;
  }
}

std::string expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(Checkpoint, DamagedFileIsRefused) {
  const Scene scene = test::scene(kGas);
  Simulation sim(scene);
  advance(sim, 50);
  const fs::path dir = scratch("damaged");
  fs::create_directories(dir);
  const std::string file = (dir / "checkpoint.h5").string();
  write_checkpoint_file(file, capture(sim, scene));
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // One flipped bit in the positions (found by their bytes): the content hash catches it.
  const double x0 = sim.state().x[0];
  const auto at = bytes.find(std::string(reinterpret_cast<const char*>(&x0), sizeof x0));
  ASSERT_NE(at, std::string::npos);
  std::string flipped = bytes;
  flipped[at + 3] ^= 0x10;
  std::ofstream(file, std::ios::binary) << flipped;
  std::string msg = expect_input_error([&] { read_checkpoint_file(file); });
  EXPECT_NE(msg.find("content hash"), std::string::npos) << msg;
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  // Cut in half, as a copy killed midway would be (the run never does that: it renames).
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  msg = expect_input_error([&] { read_checkpoint_file(file); });
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  std::ofstream(file, std::ios::binary | std::ios::trunc) << "not hdf5";
  msg = expect_input_error([&] { read_checkpoint_file(file); });
  EXPECT_NE(msg.find("cannot be opened as HDF5"), std::string::npos) << msg;
}

TEST(Checkpoint, DifferentSceneIsRefusedNamingTheKeys) {
  const Scene scene = test::scene(kGas);
  Simulation sim(scene);
  const Checkpoint c = capture(sim, scene);
  const Scene other = test::scene(kGas, {"drive.amplitude_d=0.5", "run.steps=4000"});
  const std::string msg = expect_input_error([&] { restore(c, other, "ck.h5"); });
  EXPECT_NE(msg.find("drive.amplitude_d: 0.45 -> 0.5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("run.steps: 3000 -> 4000"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("vdw."), std::string::npos) << msg;  // only what differs
}

// ---- whole runs in a directory -----------------------------------------------------------

struct Outcome {
  std::string hash;
  std::map<std::string, SeriesFingerprint> trajectory;
};

Outcome uninterrupted(const Scene& scene) {
  const fs::path dir = scratch("through");
  RunOptions o;
  o.directory = dir.string();
  o.progress = false;
  Outcome out{run_in_directory(scene, o).state_hash,
              trajectory_fingerprint((dir / "traj.h5").string())};
  return out;
}

long count_events(const fs::path& dir, const std::string& kind) {
  std::ifstream in(dir / "events.jsonl");
  long n = 0;
  for (std::string line; std::getline(in, line);)
    n += line.find("\"event\":\"" + kind + "\"") != std::string::npos;
  return n;
}

TEST(Resume, StoppedAtRandomStepsEndsBitIdentical) {
  const Scene scene = test::scene(kGas);
  const Outcome through = uninterrupted(scene);
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const fs::path dir = scratch("stopped-" + std::to_string(trial));
    // Stops at 2-4 random steps (thermo, frame and checkpoint steps included by chance).
    std::vector<long> stops;
    for (int k = 0, n = 2 + int(rng() % 3); k < n; ++k)
      stops.push_back(1 + long(rng() % (scene.steps - 1)));
    stops.push_back(500);  // a frame step
    std::sort(stops.begin(), stops.end());
    stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
    std::size_t next_stop = 0;
    RunSummary r;
    for (int attempt = 0; attempt < 10; ++attempt) {
      omp_set_num_threads(1 + attempt % 2);  // threads change nothing
      RunOptions o;
      o.directory = dir.string();
      o.progress = false;
      o.resume = attempt > 0;
      o.stop_requested = [&](long step) {
        if (next_stop < stops.size() && step == stops[next_stop]) return ++next_stop, SIGTERM;
        return 0;
      };
      try {
        r = run_in_directory(scene, o);
        break;
      } catch (const RunInterrupted& e) {
        EXPECT_EQ(e.step, stops[next_stop - 1]);
        EXPECT_EQ(read_checkpoint_file((dir / "checkpoint.h5").string()).step(), e.step);
        EXPECT_GE(trajectory_progress((dir / "traj.h5").string()).first, e.step);
      }
    }
    EXPECT_EQ(next_stop, stops.size());
    EXPECT_EQ(r.state_hash, through.hash);
    EXPECT_EQ(trajectory_fingerprint((dir / "traj.h5").string()), through.trajectory);
    EXPECT_EQ(count_events(dir, "interrupted"), long(stops.size()));
    EXPECT_EQ(count_events(dir, "resume"), long(stops.size()));
    EXPECT_FALSE(fs::exists(dir / "traj.h5.part"));
    EXPECT_TRUE(trajectory_progress((dir / "traj.h5").string()).second);
  }
  omp_set_num_threads(2);
}

// What a SIGKILL can leave: half-written temporaries, an unreadable traj.h5.part, and a
// traj.h5 committed after the last checkpoint (killed between the two renames).
TEST(Resume, FromWhatAKillLeavesBehind) {
  const Scene scene = test::scene(kGas);
  const Outcome through = uninterrupted(scene);
  const fs::path dir = scratch("killed");
  RunOptions o;
  o.directory = dir.string();
  o.progress = false;
  o.stop_requested = [](long step) { return step == 800 ? SIGINT : 0; };
  EXPECT_THROW(run_in_directory(scene, o), RunInterrupted);
  const fs::path old_checkpoint = dir / "old-checkpoint";
  fs::copy_file(dir / "checkpoint.h5", old_checkpoint);
  o.resume = true;
  o.stop_requested = [](long step) { return step == 1600 ? SIGTERM : 0; };
  EXPECT_THROW(run_in_directory(scene, o), RunInterrupted);
  // Back to the step-800 checkpoint while traj.h5 reaches step 1600, plus debris.
  fs::copy_file(old_checkpoint, dir / "checkpoint.h5", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "traj.h5.part", std::ios::trunc) << "half a file";
  std::ofstream(dir / "traj.h5.tmp", std::ios::trunc) << "half a copy";
  std::ofstream(dir / "checkpoint.h5.tmp", std::ios::trunc) << "half a checkpoint";
  EXPECT_EQ(trajectory_progress((dir / "traj.h5").string()).first, 1600);
  o.stop_requested = nullptr;
  const RunSummary r = run_in_directory(scene, o);
  EXPECT_EQ(r.first_step, 800);
  EXPECT_EQ(r.state_hash, through.hash);
  EXPECT_EQ(trajectory_fingerprint((dir / "traj.h5").string()), through.trajectory);
  // Resuming a finished run does nothing and says so.
  const RunSummary again = run_in_directory(scene, o);
  EXPECT_TRUE(again.already_complete);
  EXPECT_EQ(again.state_hash, through.hash);
  EXPECT_EQ(trajectory_fingerprint((dir / "traj.h5").string()), through.trajectory);
}

TEST(Resume, RefusesWhatItCannotContinue) {
  const Scene scene = test::scene(kGas);
  const fs::path dir = scratch("refusals");
  RunOptions o;
  o.directory = dir.string();
  o.progress = false;
  o.resume = true;
  std::string msg = expect_input_error([&] { run_in_directory(scene, o); });
  EXPECT_NE(msg.find("nothing to resume"), std::string::npos) << msg;
  o.resume = false;
  o.stop_requested = [](long step) { return step == 10 ? SIGTERM : 0; };
  EXPECT_THROW(run_in_directory(scene, o), RunInterrupted);
  // A fresh run into it would destroy the run: refused, nothing touched.
  msg = expect_input_error([&] { run_in_directory(scene, o); });
  EXPECT_NE(msg.find("--resume"), std::string::npos) << msg;
  EXPECT_EQ(read_checkpoint_file((dir / "checkpoint.h5").string()).step(), 10);
  // Another scene.
  o.resume = true;
  msg = expect_input_error([&] { run_in_directory(test::scene(kGas, {"vdw.model=off"}), o); });
  EXPECT_NE(msg.find("vdw.model: \"shifted\" -> \"off\""), std::string::npos) << msg;
  // The trajectory gone: its frames cannot be recovered, so the run is not continued.
  fs::remove(dir / "traj.h5");
  msg = expect_input_error([&] { run_in_directory(scene, o); });
  EXPECT_NE(msg.find("traj.h5 is missing"), std::string::npos) << msg;
}

}  // namespace
}  // namespace vdwgran
