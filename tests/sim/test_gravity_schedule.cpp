// Gravity and the amplitude schedule in a running simulation (issue 19, kind 14): both were
// validated by the scene parser but never simulated by a test.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/drive.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// One particle, no van der Waals force, gravity g, walls at rest: only gravity and the walls act.
std::string one_particle(double z_d, double gravity, const std::string& extra = "") {
  return "[box]\nsize_d = [10.0, 10.0, 18.5]\n[vdw]\nmodel = \"off\"\n[drive]\namplitude_d = "
         "0.0\ngravity = " +
         test::num(gravity) + "\n[init]\nmode = \"explicit\"\npositions_d = [[5.0, 5.0, " +
         test::num(z_d) + "]]\n" + extra;
}

// Velocity Verlet integrates a constant force exactly: z = z0 - g t^2 / 2, v = -g t (to rounding).
TEST(Gravity, FreeFallFollowsTheParabola) {
  const double g = 9.81;
  Simulation sim(test::scene(one_particle(10.0, g)));
  const double z0 = test::particle(sim, 0).z, d = sim.derived().diameter;
  for (int k = 0; k < 5000; ++k) sim.step(false);
  const double t = sim.time();
  const test::Particle p = test::particle(sim, 0);
  EXPECT_NEAR(p.z, z0 - 0.5 * g * t * t, 1e-12 * d)
      << "fell " << (z0 - p.z) / d << " d in " << t << " s";
  EXPECT_NEAR(p.vz, -g * t, 1e-12 * g * t);
  EXPECT_DOUBLE_EQ(p.vx, 0.0);
  EXPECT_DOUBLE_EQ(p.vy, 0.0);
}

// On the bottom wall, the wall spring holds the weight: overlap m g / k (Eq. 5), at rest.
TEST(Gravity, ParticleRestsOnTheBottomWall) {
  const double g = 9.81;
  const Derived dv = derive(test::scene(one_particle(10.0, g)));
  const double d = dv.diameter, overlap = dv.mass * g / dv.contact.k;
  const double z_eq = 0.5 * d - overlap;
  Simulation sim(test::scene(one_particle(z_eq / d, g)));
  for (int k = 0; k < 20000; ++k) sim.step(false);
  const test::Particle p = test::particle(sim, 0);
  EXPECT_NEAR(p.z, z_eq, 1e-6 * overlap) << "overlap " << overlap / d << " d";
  EXPECT_NEAR(p.vz, 0.0, 1e-9);

  // Dropped from 0.01 d above the wall, it bounces, loses its energy to the dashpot and comes
  // to rest at the same overlap.
  Simulation drop(test::scene(one_particle(0.51, g)));
  for (int k = 0; k < 400000; ++k) drop.step(false);
  EXPECT_NEAR(test::particle(drop, 0).z, z_eq, 0.05 * overlap);
  EXPECT_NEAR(test::particle(drop, 0).vz, 0.0, 1e-4);
}

// drive.schedule: a new amplitude takes effect at the first period boundary (sin = 0) at or
// after its time. The walls do not jump there; their speed 2 pi nu A cos(2 pi nu t) does, from
// 2 pi nu A_old d to 2 pi nu A_new d (an amplitude change at constant phase cannot keep both).
TEST(Schedule, AmplitudeChangesAtAPeriodBoundaryWithoutAJumpInPosition) {
  const std::string toml =
      "[box]\nsize_d = [10.0, 10.0, 18.5]\n[drive]\namplitude_d = 0.46\nfrequency = 50.0\n"
      "schedule = [[0.013, 0.2]]\n[init]\nmode = \"explicit\"\npositions_d = [[5.0, 5.0, 9.0]]\n";
  const Scene scene = test::scene(toml);
  const Drive drive(scene);
  const double d = scene.diameter, nu = scene.frequency, change = 0.02;  // ceil(0.013 nu) / nu
  const double eps = 1e-7;
  const WallState before = drive.at(change - eps), after = drive.at(change + eps);
  EXPECT_DOUBLE_EQ(before.amplitude_d, 0.46);
  EXPECT_DOUBLE_EQ(after.amplitude_d, 0.2);
  EXPECT_DOUBLE_EQ(drive.at(0.013).amplitude_d, 0.46) << "not before the period boundary";
  // Position: continuous (both sides within the wall's travel in eps of zero).
  EXPECT_NEAR(before.z_bottom, 0.0, 2 * M_PI * nu * 0.46 * d * eps * 1.001);
  EXPECT_NEAR(after.z_bottom, 0.0, 2 * M_PI * nu * 0.2 * d * eps * 1.001);
  EXPECT_NEAR(after.z_top - after.z_bottom, 18.5 * d, 1e-12 * d);
  // Speed: the jump.
  EXPECT_NEAR(before.velocity, 2 * M_PI * nu * 0.46 * d, 1e-6 * before.velocity);
  EXPECT_NEAR(after.velocity, 2 * M_PI * nu * 0.2 * d, 1e-6 * after.velocity);

  // The simulation moves its walls by the same schedule: the thermo row's wall and amplitude
  // at each step around the change equal the drive's at that time.
  Simulation sim(scene);
  const long change_step = std::lround(change / scene.dt);
  while (sim.state().step < change_step - 3) sim.step(false);
  double last_z = drive.at(sim.time()).z_bottom;
  for (int k = 0; k < 6; ++k) {
    sim.step(true);
    const Thermo t = sim.thermo();
    const WallState w = drive.at(sim.time());
    EXPECT_DOUBLE_EQ(t.wall_z, w.z_bottom) << "step " << sim.state().step;
    EXPECT_DOUBLE_EQ(t.amplitude_d, w.amplitude_d) << "step " << sim.state().step;
    EXPECT_LE(std::abs(t.wall_z - last_z), 2 * M_PI * nu * 0.46 * d * scene.dt * 1.001)
        << "the wall jumped";
    last_z = t.wall_z;
  }
  EXPECT_DOUBLE_EQ(sim.thermo().amplitude_d, 0.2);
}

}  // namespace
}  // namespace vdwgran
