// Collision counts (Books::collisions, wall_collisions: f_coll of Eqs. 8-9) with the contact
// hysteresis of ContactState: a contact is new only when the pair (or particle and wall)
// touches from beyond kSeparationGap_d. A resting bound pair counts once, a bounce once, a
// dilute elastic gas collides at the Enskog rate. (Every form of the pair loop counts alike:
// Determinism.PairLoopFormsGiveTheSameBits; checkpoints keep the counts and states bit for
// bit: Checkpoint.*.)
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sim/checkpoint.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

constexpr double d = 70e-6;

using test::num;

// Two particles on the x axis at x1 < x2 (in d) with velocities v1, v2 (m/s, along x).
std::string pair_scene(double x1, double x2, double v1, double v2, const std::string& vdw) {
  return "[box]\nsize_d = [12.0, 5.0, 5.0]\n[vdw]\nmodel = \"" + vdw +
         "\"\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\npositions_d = [[" + num(x1) +
         ", 2.5, 2.5], [" + num(x2) + ", 2.5, 2.5]]\nvelocities = [[" + num(v1) + ", 0, 0], [" +
         num(v2) + ", 0, 0]]\n";
}

// A pair at h = 1e-3 d, approaching at 1e-4 m/s (far below the capture speed, 1.8e-3 m/s), sticks
// and rests at the kink of the force at h = 0, in and out of contact by ~1e-6 d every contact
// time: the rule "touching now and not at the last step" counts each of these, the
// hysteresis one contact. The pair drifts along x at 0.01 m/s, 71 d in 0.5 s across the 12 d
// box, so the neighbour list is rebuilt (storage re-ordered, positions wrapped) many times and
// the contact state must survive every rebuild.
TEST(CollisionCounts, RestingBoundPairCountsOne) {
  const double drift = 0.01, approach = 5e-5;
  Simulation sim(
      test::scene(pair_scene(4.0, 5.001, drift + approach, drift - approach, "shifted")));
  std::uint64_t plain_rule = 0, touching_before = 0;
  for (long k = 0; k < 500000; ++k) {  // 0.5 s
    sim.step(true);
    const std::uint64_t touching = sim.thermo().contacts;
    plain_rule += touching > touching_before;
    touching_before = touching;
  }
  const double h = std::fabs(PeriodicBox::wrap_delta(
                       test::particle(sim, 1).x - test::particle(sim, 0).x, 12.0 * d)) -
                   d;
  std::printf(
      "bound pair, 0.5 s: %llu collision(s), %llu by the plain rule, %ld list builds, h = %.3g d\n",
      (unsigned long long)sim.state().books.collisions, (unsigned long long)plain_rule,
      sim.neighbours().builds(), h / d);
  EXPECT_LT(std::fabs(h), 1e-3 * d) << "the pair must stay bound";
  EXPECT_GT(sim.neighbours().builds(), 20);
  EXPECT_GT(plain_rule, 3000u);  // 7,644 per second measured before the hysteresis
  EXPECT_EQ(sim.state().books.collisions, 1u);
  RecordProperty("plain_rule_contacts", std::to_string(plain_rule));
}

// The states go through a checkpoint: the bound pair, resumed while it chatters, counts no
// new contact (a restore that lost them would count one at the next touch).
TEST(CollisionCounts, BoundPairResumedCountsNoNewContact) {
  const Scene scene = test::scene(pair_scene(4.0, 5.001, 5e-5, -5e-5, "shifted"));
  Simulation sim(scene);
  for (long k = 0; k < 50000; ++k) sim.step(false);
  ASSERT_EQ(sim.state().books.collisions, 1u);
  Simulation resumed = restore(capture(sim, scene), scene, "<memory>");
  for (long k = 0; k < 50000; ++k) resumed.step(false);
  EXPECT_EQ(resumed.state().books.collisions, 1u);
}

// A head-on bounce counts one collision: without vdW, and with vdW above the capture speed
// (the pair leaves through the well); a bounce off the bottom wall counts one wall collision.
TEST(CollisionCounts, BounceCountsOne) {
  for (const char* vdw : {"off", "shifted"}) {
    Simulation sim(test::scene(pair_scene(4.0, 5.5, 0.01, -0.01, vdw)));
    // Contact at 1.75 ms; at 20 ms the pair is 5.7 d apart, 6.3 d across the periodic ends.
    for (long k = 0; k < 20000; ++k) sim.step(false);
    EXPECT_GT(std::fabs(PeriodicBox::wrap_delta(test::particle(sim, 1).x - test::particle(sim, 0).x,
                                                12.0 * d)),
              2.0 * d)
        << vdw;
    EXPECT_EQ(sim.state().books.collisions, 1u) << vdw;
  }
  Simulation wall(test::scene(
      "[box]\nsize_d = [5.0, 5.0, 5.0]\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\n"
      "positions_d = [[2.5, 2.5, 1.0]]\nvelocities = [[0, 0, -0.01]]\n"));
  for (long k = 0; k < 20000; ++k) wall.step(false);
  EXPECT_GT(test::particle(wall, 0).vz, 0);
  EXPECT_EQ(wall.state().books.wall_collisions, 1u);
}

// A particle resting on the bottom wall under gravity (the paper's check value, 1e-4 m/s^2)
// with two bound particles above it: the pair chatter kicks it off the wall and back (75
// wall contacts in 1 s by the plain rule); with the hysteresis, one per wall contact and
// one per bond.
TEST(CollisionCounts, ColumnRestingOnTheWallCountsOnce) {
  Simulation sim(
      test::scene("[box]\nsize_d = [5.0, 5.0, 8.0]\n[drive]\namplitude_d = 0.0\ngravity = "
                  "1e-4\n[init]\nmode = \"explicit\"\n"
                  "positions_d = [[2.5, 2.5, 0.5], [2.5, 2.5, 1.5001], [2.5, 2.5, 2.5002]]\n"));
  for (long k = 0; k < 300000; ++k) sim.step(false);
  EXPECT_EQ(sim.state().books.wall_collisions, 1u);
  EXPECT_EQ(sim.state().books.collisions, 2u);
}

// A dilute elastic gas (restitution 1, vdW off, walls at rest, phi = 0.1) collides at the
// Enskog rate per particle, nu = 4 sqrt(pi) n d^2 sqrt(kT/m) chi(phi), chi = (1 - phi/2) /
// (1 - phi)^3, n = N / (Lx Ly (Lz - d)) (the centres reach within d/2 of the walls), with two
// corrections of a few percent:
//   - walls: a particle within d of the boundary of the centres has a part of its collision
//     sphere cut off (a quarter of it on average), so the walls take a share d / (2 (Lz - d))
//     of the rate (1.7% here);
//   - soft contacts: each lasts t_c = 1.26e-4 s (elastic), in which a hard sphere would fly
//     on, so the rate is nu / (1 + nu t_c) (1.8% lower here).
// Counted after 2 ms (a quarter of a free time: the random start relaxes) over 30 ms, about
// 4 collisions per particle, 8,000 in all (1.1% statistical error); dt = 4e-6 s, 31 steps
// per contact. Measured: 0.979 of the expected rate (0.945 of the plain Enskog rate; 0.984
// with dt = 2e-6 s over 40 ms); the kinetic energy changes by less than 1e-4. The tolerance,
// 4%, is the statistical error (1.1%) and what the wall correction leaves out (the density
// of a hard-sphere gas at a wall is higher than in the bulk).
TEST(CollisionCounts, DiluteElasticGasCollidesAtTheEnskogRate) {
  const double lx = 27, ly = 27, lz = 30;
  const long n_particles = 4000;
  const Scene scene =
      test::scene("[particles]\ncount = " + std::to_string(n_particles) + "\n[box]\nsize_d = [" +
                  num(lx) + ", " + num(ly) + ", " + num(lz) +
                  "]\n[contact]\nrestitution = 1.0\n[vdw]\nmodel = \"off\"\n[drive]\n"
                  "amplitude_d = 0.0\n[init]\nspeed = 0.01\n[run]\ndt = 4e-6\nseed = 7\n");
  omp_set_num_threads(2);
  Simulation sim(scene);
  const long warmup = 500, steps = 7500;
  for (long k = 0; k < warmup; ++k) sim.step(k == warmup - 1);
  const double kinetic_start = sim.thermo().kinetic_energy;
  const std::uint64_t start = sim.state().books.collisions;
  for (long k = 0; k < steps; ++k) sim.step(k == steps - 1);
  const double kinetic_end = sim.thermo().kinetic_energy;
  const double collisions = double(sim.state().books.collisions - start);
  const double m = sim.derived().mass, duration = double(steps) * scene.dt;
  const double measured = 2.0 * collisions / (double(n_particles) * duration);

  const double n = double(n_particles) / (lx * ly * (lz - 1.0) * d * d * d);
  const double phi = n * M_PI * d * d * d / 6.0, chi = (1.0 - 0.5 * phi) / std::pow(1.0 - phi, 3);
  const double kt_over_m =
      2.0 * 0.5 * (kinetic_start + kinetic_end) / (3.0 * double(n_particles) * m);
  const double enskog = 4.0 * std::sqrt(M_PI) * n * d * d * std::sqrt(kt_over_m) * chi;
  const double with_walls = enskog * (1.0 - 1.0 / (2.0 * (lz - 1.0)));
  const double expected = with_walls / (1.0 + with_walls * sim.derived().contact_time_pair);
  std::printf(
      "gas phi = %.4f: %.0f collisions, %.2f /s per particle; Enskog %.2f /s, corrected %.2f "
      "(ratio %.4f, %.4f to Enskog); kinetic energy %.5g -> %.5g J\n",
      phi, collisions, measured, enskog, expected, measured / expected, measured / enskog,
      kinetic_start, kinetic_end);
  EXPECT_NEAR(kinetic_end / kinetic_start, 1.0, 1e-3) << "the gas must not cool";
  EXPECT_NEAR(measured / expected, 1.0, 0.04);
  RecordProperty("collision_rate_over_enskog", num(measured / expected));
}

}  // namespace
}  // namespace vdwgran
