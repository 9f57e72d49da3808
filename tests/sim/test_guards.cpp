// Guarded numerics: each guard fires on a scene made to trip it, with exit-3 semantics
// (SimulationError naming the step, the particle and the quantity), and the last good
// checkpoint and the trajectory stay readable and valid.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>

#include "sim/checkpoint.hpp"
#include "sim/error.hpp"
#include "sim/guards.hpp"
#include "sim/hdf5_io.hpp"
#include "sim/run.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("vdwgran-test-guards-" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  return p;
}

// Two particles in a 10 x 10 x 18.5 d box, explicit positions (d) and velocities (m/s).
std::string two(const std::string& p0, const std::string& p1, const std::string& v0,
                const std::string& v1, const std::string& extra = "") {
  return "[box]\nsize_d = [10.0, 10.0, 18.5]\n[vdw]\nmodel = \"off\"\n[init]\nmode = "
         "\"explicit\"\npositions_d = [[" +
         p0 + "], [" + p1 + "]]\nvelocities = [[" + v0 + "], [" + v1 + "]]\n" + extra;
}

// Runs `toml` in a fresh directory; returns the SimulationError's message ("" if none).
std::string run_until_stopped(const std::string& name, const std::string& toml,
                              fs::path* out_dir = nullptr,
                              const std::vector<std::array<double, 3>>& velocities = {}) {
  const fs::path dir = scratch(name);
  if (out_dir) *out_dir = dir;
  RunOptions o;
  o.directory = dir.string();
  o.progress = false;
  Scene scene = test::scene(toml);
  if (!velocities.empty()) scene.velocities = velocities;
  try {
    run_in_directory(scene, o);
  } catch (const SimulationError& e) {
    return e.what();
  }
  return "";
}

void expect_all(const std::string& msg, const std::vector<std::string>& fragments) {
  EXPECT_FALSE(msg.empty()) << "no guard fired";
  for (const auto& f : fragments)
    EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
}

// Exact binary fractions (d = 2^-14 m, dt = 2^-20 s, v = d/dt): both particles land on the
// same point after one step, and the contact normal is 0/0. The parser refuses a velocity of
// a diameter per step, so the scene is given to the library directly.
TEST(Guards, NotANumberNamesTheParticleAndQuantity) {
  fs::path dir;
  const std::string msg =
      run_until_stopped("nan",
                        "[particles]\ndiameter = 6.103515625e-05\n" +
                            two("4.0, 5.0, 5.0", "6.0, 5.0, 5.0", "0.0, 0.0, 0.0", "0.0, 0.0, 0.0",
                                "[run]\ndt = 9.5367431640625e-07\nsteps = 50\nthermo_every = 1\n"),
                        &dir, {{64.0, 0.0, 0.0}, {-64.0, 0.0, 0.0}});
  expect_all(msg,
             {"step 1 ", "particle 0", "not finite", "run.dt", "last good checkpoint is step 0"});
  // The last good checkpoint is there, readable, and passes the guards.
  Scene scene =
      parse_scene_text("[particles]\ndiameter = 6.103515625e-05\n" +
                           two("4.0, 5.0, 5.0", "6.0, 5.0, 5.0", "0.0, 0.0, 0.0", "0.0, 0.0, 0.0",
                               "[run]\ndt = 9.5367431640625e-07\nsteps = 50\nthermo_every = 1\n"),
                       "<test>");
  scene.velocities = {{64.0, 0.0, 0.0}, {-64.0, 0.0, 0.0}};
  const Checkpoint c = read_checkpoint_file((dir / "checkpoint.h5").string());
  EXPECT_EQ(c.step(), 0);
  Simulation good = restore(c, scene, "ck");
  EXPECT_NO_THROW(check_physical_state(good, guard_limits(good.derived())));
  EXPECT_EQ(trajectory_progress((dir / "traj.h5").string()), std::make_pair(0L, false));
  std::ifstream events(dir / "events.jsonl");
  std::string all((std::istreambuf_iterator<char>(events)), {});
  EXPECT_NE(all.find("\"event\":\"error\""), std::string::npos);
  EXPECT_NE(all.find("\"exit\":3"), std::string::npos);
}

// 1 m/s (100 times the wall's peak speed at the default amplitude) at the top wall: the wall
// spring cannot stop it (k (d/2)^2 / 2 = 3e-10 J < m v^2 / 2 = 8e-10 J).
TEST(Guards, WallOverlapBeyondTheBound) {
  const std::string msg = run_until_stopped(
      "wall-overlap", two("5.0, 5.0, 16.5", "5.0, 5.0, 10.0", "0.0, 0.0, 1.0", "0.0, 0.0, 0.0",
                          "[run]\nsteps = 400\nthermo_every = 10\n"));
  expect_all(msg,
             {"particle 0 overlaps the top wall by", "beyond the physical bound 0.2 d", "vz = "});
}

TEST(Guards, LeavingThroughAWall) {
  const std::string msg = run_until_stopped(
      "left-top", two("5.0, 5.0, 16.5", "5.0, 5.0, 10.0", "0.0, 0.0, 1.0", "0.0, 0.0, 0.0",
                      "[run]\nsteps = 400\nthermo_every = 400\n"));
  expect_all(msg, {"step 400 ", "particle 0 left the box through the top wall", "z = "});
  const std::string down = run_until_stopped(
      "left-bottom", two("5.0, 5.0, 5.0", "5.0, 5.0, 2.0", "0.0, 0.0, 0.0", "0.0, 0.0, -1.0",
                         "[run]\nsteps = 400\nthermo_every = 400\n"));
  expect_all(down, {"particle 1 left the box through the bottom wall"});
}

TEST(Guards, MovingMoreThanABoxLengthInAStep) {
  const std::string msg =
      run_until_stopped("fast",
                        two("4.0, 5.0, 5.0", "5.0, 5.0, 10.0", "0.0, 0.0, 0.0", "0.0, 0.0, 0.0",
                            "[run]\nsteps = 10\nthermo_every = 1\n"),
                        nullptr, {{1.0e4, 0.0, 0.0}, {0.0, 0.0, 0.0}});
  expect_all(msg, {"step 1 ", "particle 0 left the periodic box", "more than a box length"});
}

// Head-on at 1 m/s relative speed: the spring compresses to v sqrt(m_eff / k) = 0.57 d.
TEST(Guards, PairOverlapBeyondTheBound) {
  const std::string msg = run_until_stopped(
      "pair-overlap", two("4.0, 5.0, 9.0", "5.5, 5.0, 9.0", "0.5, 0.0, 0.0", "-0.5, 0.0, 0.0",
                          "[run]\nsteps = 300\nthermo_every = 5\n"));
  expect_all(msg,
             {"particles 0 and 1 overlap by", "beyond the physical bound 0.2 d", "relative speed"});
}

TEST(Guards, OverlappingInitialStateIsAnInputError) {
  try {
    run_until_stopped("initial", two("4.0, 5.0, 9.0", "4.5, 5.0, 9.0", "0.0, 0.0, 0.0",
                                     "0.0, 0.0, 0.0", "[run]\nsteps = 10\n"));
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    expect_all(e.what(), {"initial state is not valid", "particles 0 and 1 overlap by 0.5 d"});
  }
}

TEST(Guards, BoundFollowsTheWell) {
  const Derived normal = derive(test::scene(""));
  EXPECT_DOUBLE_EQ(guard_limits(normal).max_overlap, 0.2 * normal.diameter);
  const Derived printed = derive(test::scene("[vdw]\nshift_scale = \"paper-printed\"\n"));
  const double bound = guard_limits(printed).max_overlap / printed.diameter;
  std::printf("overlap bound: %.3g d (shifted, default), %.3g d (paper-printed H_shift)\n", 0.2,
              bound);
  EXPECT_GT(bound, 0.4);
  EXPECT_LE(bound, 0.5);
}

}  // namespace
}  // namespace vdwgran
