// Hard cases (issue 6): a collision at 100x the wall speed; the original Hamaker law near h0
// (the dt it needs, and that the shifted law does not); a particle squeezed between a wall at
// peak speed and a column of neighbours; a dense crystal block with many simultaneous
// contacts; runs at the dt limit and just above it. Each prints its numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sim/error.hpp"
#include "sim/guards.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

using test::num;

// Two particles on the x axis at y = 5 d, z = 9 d (the box is 10 x 10 x 18.5 d).
std::string pair_scene(double x0, double x1, double v0, double v1, const std::string& extra) {
  return "[box]\nsize_d = [10.0, 10.0, 18.5]\n[init]\nmode = \"explicit\"\npositions_d = [[" +
         num(x0) + ", 5.0, 9.0], [" + num(x1) + ", 5.0, 9.0]]\nvelocities = [[" + num(v0) +
         ", 0, 0], [" + num(v1) + ", 0, 0]]\n" + extra;
}

double gap(const Simulation& sim) {  // h = |x1 - x0| - d
  const auto a = test::particle(sim, 0), b = test::particle(sim, 1);
  return std::fabs(PeriodicBox::wrap_delta(b.x - a.x, sim.derived().box[0])) -
         sim.derived().diameter;
}

struct Collision {
  double restitution, max_overlap_d;
  bool guard_fired;
};

// A head-on pair collision at relative speed v (vdW off), guards checked every step.
Collision head_on(double v, double restitution, double dt = 1e-6) {
  Simulation sim(test::scene(pair_scene(4.0, 5.5, 0.5 * v, -0.5 * v,
                                        "[vdw]\nmodel = \"off\"\n[contact]\nrestitution = " +
                                            num(restitution) + "\n[run]\ndt = " + num(dt) + "\n")));
  const GuardLimits limits = guard_limits(sim.derived());
  Collision c{0, 0, false};
  bool touched = false;
  for (long k = 0; k < 2000000; ++k) {
    sim.step(false);
    const double h = gap(sim);
    c.max_overlap_d = std::max(c.max_overlap_d, -h / sim.derived().diameter);
    try {
      check_physical_state(sim, limits);
    } catch (const SimulationError&) {
      c.guard_fired = true;
    }
    touched |= h < 0;
    if (touched && h > 0.05 * sim.derived().diameter) break;
  }
  const auto a = test::particle(sim, 0), b = test::particle(sim, 1);
  c.restitution = (b.vx - a.vx) / v;
  return c;
}

TEST(HardCases, CollisionAtHundredTimesTheWallSpeed) {
  const double wall = derive(test::scene("")).wall_peak_speed;  // 2 pi nu A, A = 0.46 d
  const Collision slow = head_on(10 * wall, 0.9), fast = head_on(100 * wall, 0.9);
  std::printf(
      "head-on at 10x the wall speed (%.3g m/s): restitution %.5f, max overlap %.3f d, guard %s\n",
      10 * wall, slow.restitution, slow.max_overlap_d, slow.guard_fired ? "fired" : "silent");
  std::printf(
      "head-on at 100x the wall speed (%.3g m/s): restitution %.5f, max overlap %.3f d, guard %s\n",
      100 * wall, fast.restitution, fast.max_overlap_d, fast.guard_fired ? "fired" : "silent");
  // The integration stays right (126 steps per contact whatever the speed: the spring is linear)...
  EXPECT_NEAR(slow.restitution, 0.9, 2e-3);
  EXPECT_NEAR(fast.restitution, 0.9, 2e-3);
  EXPECT_FALSE(slow.guard_fired);
  // ... but half a diameter of overlap is outside the model: the run is stopped, not continued.
  EXPECT_GT(fast.max_overlap_d, 0.4);
  EXPECT_TRUE(fast.guard_fired);
}

// Energy error of one capture by the vdW well: the pair starts at rest at gap h_start, falls
// in, bounces (restitution 1: no dashpot), and climbs back out; E = KE + U is conserved
// exactly by the dynamics. Returns max |E - E(0)| over the whole event / the energy released
// from h_start to contact.
double capture_energy_error(const std::string& vdw, double h_start_m, double dt) {
  const double d = 70e-6;
  Simulation sim(test::scene(pair_scene(
      4.0, 5.0 + h_start_m / d, 0, 0,
      vdw + "[contact]\nrestitution = 1.0\n[drive]\namplitude_d = 0.0\n[run]\ndt = " + num(dt) +
          "\n")));
  const double e0 = sim.thermo().kinetic_energy + sim.thermo().vdw_energy;
  const double released = sim.derived().well_depth + sim.thermo().vdw_energy;  // U(h_start) - U(0)
  double worst = 0;
  bool touched = false;
  for (long k = 0; k < 200000000; ++k) {
    sim.step(true);
    const Thermo t = sim.thermo();
    worst = std::max(worst, std::fabs(t.kinetic_energy + t.vdw_energy + t.contact_energy - e0));
    const double h = gap(sim);
    touched |= h < 0;
    if (touched && h > 0.5 * h_start_m) break;
  }
  return worst / released;
}

TEST(HardCases, HamakerNearSaturationNeedsATinyStepTheShiftedLawDoesNot) {
  const std::string hamaker = "[vdw]\nmodel = \"hamaker\"\n",
                    shifted = "[vdw]\nmodel = \"shifted\"\n";
  const double h_start = 20e-9;  // 20 h0: the pair reaches h0 at 1e-3 m/s and crosses it in ~1 us
  std::printf("capture from rest at h = 20 nm, max |E - E0| / (energy released):\n");
  const double dts[4] = {1e-6, 1e-7, 3e-8, 1e-8};
  double err[4];
  for (int k = 0; k < 4; ++k) {
    err[k] = capture_energy_error(hamaker, h_start, dts[k]);
    std::printf("  hamaker  dt = %.0e s: %.3g\n", dts[k], err[k]);
  }
  const double shifted_err = capture_energy_error(shifted, h_start, 1e-6);
  std::printf("  shifted  dt = 1e-06 s: %.3g\n", shifted_err);
  EXPECT_GT(err[0], 0.1);    // the paper's dt is far too coarse for Eq. (3)...
  EXPECT_LT(err[2], 0.015);  // ... which needs ~3e-8 s for 1 % (the run warns above that)
  EXPECT_LT(err[3], 0.005);
  EXPECT_LT(shifted_err, 0.01);  // Eq. (4) is fine at the paper's dt
}

// Particle 0 rests on the bottom wall, which moves up at its peak speed (A = 0.7 d, t = 0);
// a column of five particles comes down on it at the same speed.
TEST(HardCases, SqueezedBetweenAWallAtPeakSpeedAndNeighbours) {
  const double v = 2 * M_PI * 50.0 * 0.7 * 70e-6;
  std::string positions, velocities;
  for (int k = 0; k < 6; ++k) {
    positions += std::string(k ? ", " : "") + "[5.0, 5.0, " + num(0.5 + k) + "]";
    velocities += std::string(k ? ", " : "") + "[0.0, 0.0, " + num(k ? -v : 0.0) + "]";
  }
  Simulation sim(
      test::scene("[box]\nsize_d = [10.0, 10.0, 18.5]\n[drive]\namplitude_d = 0.7\n[init]\nmode = "
                  "\"explicit\"\npositions_d = [" +
                  positions + "]\nvelocities = [" + velocities + "]\n"));
  const GuardLimits limits = guard_limits(sim.derived());
  const std::uint64_t touching_at_start = sim.thermo().contacts;
  double worst_pair = 0, worst_wall = 0, worst_residual = 0;
  for (long k = 0; k < 3000; ++k) {
    sim.step(true);
    ASSERT_NO_THROW(check_physical_state(sim, limits)) << "step " << sim.state().step;
    const Thermo t = sim.thermo();
    worst_pair = std::max(worst_pair, t.max_overlap_d);
    const auto p0 = test::particle(sim, 0);
    worst_wall = std::max(worst_wall, (0.5 * 70e-6 - (p0.z - t.wall_z)) / 70e-6);
    worst_residual = std::max(worst_residual, std::fabs(t.balance_residual) /
                                                  (t.wall_work + t.dissipated_energy + 1e-30));
  }
  std::printf(
      "squeeze at %.4g m/s: max pair overlap %.4f d, max wall overlap %.4f d, |residual| / (W + D) "
      "%.2g\n",
      v, worst_pair, worst_wall, worst_residual);
  EXPECT_LT(worst_pair, 0.05);
  EXPECT_LT(worst_wall, 0.05);
  EXPECT_GT(worst_wall, 0.0);
  EXPECT_LT(worst_residual, 1e-3);
  // Each of the five pairs of the column touches: the pairs that touch at step 0 (spaced d
  // apart, some overlap by rounding) count no new contact; the rest count one each.
  std::printf("pairs touching at step 0: %llu, collisions %llu\n",
              (unsigned long long)touching_at_start,
              (unsigned long long)sim.state().books.collisions);
  EXPECT_EQ(touching_at_start + sim.state().books.collisions, 5u);
}

// An FCC block, 4 x 4 x 4 cells (256 particles), nearest neighbours at 0.999 d: every particle
// touches 12 neighbours (8 on the two free faces), 1408 contacts at once, periodic in x and y.
std::string crystal_block(const std::string& extra) {
  const double s = 0.999, a = std::sqrt(2.0) * s;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::string positions;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        for (const auto& b : basis)
          positions += std::string(positions.empty() ? "" : ", ") + "[" +
                       num((i + b[0] + 0.25) * a) + ", " + num((j + b[1] + 0.25) * a) + ", " +
                       num(1.0 + (k + b[2]) * a) + "]";
  return "[box]\nsize_d = [" + num(4 * a) + ", " + num(4 * a) +
         ", 7.0]\n[vdw]\nmodel = \"off\"\n[contact]\n"
         "restitution = 1.0\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\npositions_d "
         "= [" +
         positions + "]\n" + extra;
}

struct BlockRun {
  double energy_error;  // max |E - E0| / E0
  long guard_step;      // -1 if the guards never fired
};
BlockRun run_block(const Scene& scene, long steps) {
  Simulation sim(scene);
  const GuardLimits limits = guard_limits(sim.derived());
  const double e0 = sim.thermo().kinetic_energy + sim.thermo().contact_energy;
  BlockRun r{0, -1};
  for (long k = 0; k < steps; ++k) {
    sim.step(true);
    const Thermo t = sim.thermo();
    r.energy_error =
        std::max(r.energy_error, std::fabs(t.kinetic_energy + t.contact_energy - e0) / e0);
    try {
      check_physical_state(sim, limits);
    } catch (const SimulationError&) {
      r.guard_step = sim.state().step;
      break;
    }
  }
  return r;
}

TEST(HardCases, DenseCrystalBlockManySimultaneousContacts) {
  Simulation sim(test::scene(crystal_block("")));
  EXPECT_EQ(sim.thermo().contacts, 1408u);
  const BlockRun r = run_block(test::scene(crystal_block("")), 3000);
  std::printf(
      "FCC block, 1408 contacts at step 0, dt = 1e-6 s: max |E - E0| / E0 = %.2g over 3000 steps\n",
      r.energy_error);
  EXPECT_EQ(r.guard_step, -1);
  EXPECT_LT(r.energy_error, 1e-3);
}

// The dt limit the scene enforces is t_c / 10. At it: a pair's restitution within a few
// percent, the crystal block stable. Just above: refused. Past the Verlet limit 2/omega_0 of
// a pair (which the parser refuses long before), forced through the API: the block blows up
// and the guards stop it.
TEST(HardCases, TimeStepAtTheLimitAndJustAbove) {
  const Derived dv = derive(test::scene(""));
  const double limit = dv.contact_time_pair / 10, verlet = dv.dt_stability;
  const Collision at = head_on(0.02, 0.9, 0.999 * limit);
  const BlockRun block =
      run_block(test::scene(crystal_block("[run]\ndt = " + num(0.999 * limit) + "\n")), 3000);
  std::printf("dt limit t_c/10 = %.4g s (Verlet limit of a pair 2/omega_0 = %.4g s)\n", limit,
              verlet);
  std::printf(
      "  at 0.999 x limit: pair restitution %.4f (asked 0.9); FCC block max |dE|/E0 = %.3g, guard "
      "%s\n",
      at.restitution, block.energy_error, block.guard_step < 0 ? "silent" : "fired");
  EXPECT_NEAR(at.restitution, 0.9, 0.05);
  EXPECT_EQ(block.guard_step, -1);
  EXPECT_LT(block.energy_error, 0.05);
  try {
    test::scene("[run]\ndt = " + num(1.001 * limit) + "\n");
    ADD_FAILURE() << "dt just above the limit accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.dt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("stability"), std::string::npos) << e.what();
  }
  for (double f : {0.5, 0.7, 0.99}) {
    Scene forced = test::scene(crystal_block(""));
    forced.dt = f * verlet;
    const BlockRun r = run_block(forced, 3000);
    std::printf(
        "  forced dt = %.2f x 2/omega_0: FCC block max |dE|/E0 = %.3g, guard %s at step %ld\n", f,
        r.energy_error, r.guard_step < 0 ? "silent" : "fired", r.guard_step);
    if (f == 0.99) {
      EXPECT_GT(r.guard_step, 0);
    }
  }
}

// A particle a hair below y = 0 (a crystal row placed at y = 0 exactly and nudged by its
// neighbours): y + Ly rounds to exactly Ly, which is outside [0, Ly). Found by the crystal
// checks of issue 7; the wrap now puts it at 0.
TEST(HardCases, WrapOfATinyNegativeCoordinateStaysInTheBox) {
  // Particle 0 drifts to y ~ -1e-23 m; particle 1 moves fast enough to force rebuilds.
  Simulation sim(test::scene(
      "[box]\nsize_d = [10.0, 10.0, 18.5]\n[vdw]\nmodel = \"off\"\n[init]\nmode = \"explicit\"\n"
      "positions_d = [[5.0, 0.0, 5.0], [0.0, 5.0, 9.0]]\nvelocities = [[0, -1e-20, 0], [-0.05, 0, "
      "0]]\n"
      "[run]\ndt = 2e-6\n"));
  for (int k = 0; k < 200; ++k) ASSERT_NO_THROW(sim.step(false)) << "step " << k;
  EXPECT_GE(sim.neighbours().builds(), 3);
  // Between rebuilds a particle may stray up to half the skin outside the box (not wrapped).
  const double ly = sim.derived().box[1], stray = 0.5 * sim.scene().skin_d * sim.derived().diameter;
  const auto p = test::particle(sim, 0);
  EXPECT_TRUE(p.y > -stray && p.y < ly) << "y = " << p.y;
}

}  // namespace
}  // namespace vdwgran
