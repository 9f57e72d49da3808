// Measured restitution of a head-on pair and of a wall collision, and van der Waals capture.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "sim/probes.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

constexpr double d = 70e-6;

using test::num;

double measured_pair_restitution(double v, double restitution, double dt) {
  ProbeSettings p;
  p.restitution = restitution;
  p.dt = dt;
  return vdwgran::measured_pair_restitution(v, p);
}

double measured_wall_restitution(double v, double restitution, double dt) {
  ProbeSettings p;
  p.restitution = restitution;
  p.dt = dt;
  return vdwgran::measured_wall_restitution(v, p);
}

// Two particles on the x axis, approaching at relative speed 2v, vdW as given.
std::string pair_scene(double v, double restitution, const std::string& vdw, double dt) {
  return "[box]\nsize_d = [12.0, 5.0, 5.0]\n[contact]\nrestitution = " + num(restitution) +
         "\n[vdw]\nmodel = \"" + vdw +
         "\"\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\n" +
         "positions_d = [[4.0, 2.5, 2.5], [5.5, 2.5, 2.5]]\nvelocities = [[" + num(v) +
         ", 0, 0], [" + num(-v) + ", 0, 0]]\n[run]\ndt = " + num(dt) + "\n";
}

TEST(Collisions, PairRestitutionAtPaperTimeStep) {
  double eps = measured_pair_restitution(0.01, 0.9, 1e-6);
  EXPECT_NEAR(eps, 0.9, 2e-3) << "measured " << eps;
  RecordProperty("measured_pair_restitution", num(eps));
}

TEST(Collisions, ElasticPairReturnsTheSpeed) {
  // Velocity Verlet conserves energy up to O((omega dt)^2) across the kink of the spring at
  // first contact: (pi / 126)^2 = 6e-4 in energy at dt = 1e-6 s. The measured error must be
  // below 2e-4 and fall as dt^2 (at least threefold when dt is halved).
  double coarse = std::fabs(measured_pair_restitution(0.01, 1.0, 1e-6) - 1.0);
  double fine = std::fabs(measured_pair_restitution(0.01, 1.0, 0.5e-6) - 1.0);
  EXPECT_LT(coarse, 2e-4);
  EXPECT_LT(fine, coarse / 3) << "coarse " << coarse << " fine " << fine;
  RecordProperty("elastic_pair_speed_error", num(coarse));
}

TEST(Collisions, PairRestitutionIndependentOfSpeed) {
  // A linear spring-dashpot has a speed-independent restitution.
  EXPECT_NEAR(measured_pair_restitution(0.001, 0.9, 1e-6),
              measured_pair_restitution(0.05, 0.9, 1e-6), 2e-3);
}

TEST(Collisions, WallRestitutionAtPaperTimeStep) {
  double eps = measured_wall_restitution(0.01, 0.9, 1e-6);
  EXPECT_NEAR(eps, 0.9, 2e-3) << "measured " << eps;
  double coarse = std::fabs(measured_wall_restitution(0.01, 1.0, 1e-6) - 1.0);
  double fine = std::fabs(measured_wall_restitution(0.01, 1.0, 0.5e-6) - 1.0);
  EXPECT_LT(coarse, 2e-4);
  EXPECT_LT(fine, coarse / 3) << "coarse " << coarse << " fine " << fine;
}

TEST(Collisions, OnsetPhaseMovesTheContactWithinAStep) {
  // The probes' phase argument starts the collision that fraction of one step's travel
  // further out: phase 1 is the phase-0 collision one step later (same result to rounding),
  // while phase 1/2 begins the contact half a step later, which changes a coarse step's
  // restitution by more than rounding but keeps it within the error of that step.
  ProbeSettings p;
  p.dt = 5e-6;
  for (const char* law : {"off", "shifted"}) {
    p.vdw_model = law;
    const double pair0 = vdwgran::measured_pair_restitution(0.01, p, 0.0);
    EXPECT_NEAR(vdwgran::measured_pair_restitution(0.01, p, 1.0), pair0, 1e-10) << law;
    const double pair_half = vdwgran::measured_pair_restitution(0.01, p, 0.5);
    EXPECT_GT(std::fabs(pair_half - pair0), 1e-7) << law;
    EXPECT_NEAR(pair_half, pair0, 0.02) << law;
    const double wall0 = vdwgran::measured_wall_restitution(0.01, p, 0.0);
    EXPECT_NEAR(vdwgran::measured_wall_restitution(0.01, p, 1.0), wall0, 1e-10) << law;
    const double wall_half = vdwgran::measured_wall_restitution(0.01, p, 0.5);
    EXPECT_GT(std::fabs(wall_half - wall0), 1e-7) << law;
    EXPECT_NEAR(wall_half, wall0, 0.02) << law;
  }
}

TEST(Collisions, CaptureSpeedPhaseAndBracket) {
  // Phase 1 repeats every trial of the bisection one step later: the same capture speed. A
  // bracket given around it finds it again.
  ProbeSettings p;
  p.vdw_model = "shifted";
  const double v0 = measured_capture_speed(p, 0.02);
  EXPECT_DOUBLE_EQ(measured_capture_speed(p, 0.02, 1.0), v0);
  EXPECT_NEAR(measured_capture_speed(p, 0.02, 0.0, 0.8 * v0, 1.25 * v0), v0, 0.03 * v0);
  EXPECT_TRUE(
      std::isnan(measured_capture_speed(p, 0.02, 0.0, 1.5 * v0, 2.0 * v0)));  // bracket misses it
}

TEST(Collisions, EnergyBalanceProbeSeeds) {
  // Two seeds are two different gases: different residuals, both small against the work.
  ProbeSettings p;
  p.vdw_model = "shifted";
  const double one = energy_balance_error(p, 0.002, 1), two = energy_balance_error(p, 0.002, 2);
  EXPECT_LT(one, 1e-3);
  EXPECT_LT(two, 1e-3);
  EXPECT_NE(one, two);
}

TEST(Collisions, VdwAttractsParticlesAtRest) {
  // Two particles at rest at h = 0.1 d move towards each other, for both laws.
  for (const char* law : {"shifted", "hamaker"}) {
    Scene s = test::scene("[box]\nsize_d = [12.0, 5.0, 5.0]\n[vdw]\nmodel = \"" + std::string(law) +
                          "\"\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\n"
                          "positions_d = [[4.0, 2.5, 2.5], [5.1, 2.5, 2.5]]\n");
    Simulation sim(s);
    for (int k = 0; k < 100; ++k) sim.step(false);
    EXPECT_GT(test::particle(sim, 0).vx, 0) << law;
    EXPECT_LT(test::particle(sim, 1).vx, 0) << law;
    EXPECT_LT(test::particle(sim, 1).x - test::particle(sim, 0).x, 1.1 * d) << law;
  }
}

TEST(Collisions, MeasuredCaptureSpeedNearTheEstimate) {
  // The estimate of `vdwgran info` (elastic-contact approximation) against a bisection on
  // real collisions: same order, within 30%.
  ProbeSettings p;
  p.vdw_model = "shifted";
  const double measured = measured_capture_speed(p, 0.02),
               estimate = derive(test::scene("")).capture_speed;
  EXPECT_NEAR(measured, estimate, 0.3 * estimate)
      << "measured " << measured << " estimate " << estimate;
  RecordProperty("capture_speed_measured", num(measured));
}

TEST(Collisions, SlowPairIsCapturedFastPairEscapes) {
  // Below the capture speed of `vdwgran info` (1.81e-3 m/s relative at the defaults) a pair
  // sticks; well above it, it bounces apart.
  Derived dv = derive(test::scene(""));
  for (double factor : {0.5, 2.0}) {
    double v = 0.5 * factor * dv.capture_speed;
    Simulation sim(test::scene(pair_scene(v, 0.9, "shifted", 1e-6)));
    for (int k = 0; k < 200000; ++k) sim.step(false);
    double gap = test::particle(sim, 1).x - test::particle(sim, 0).x - d;
    if (factor < 1)
      EXPECT_LT(gap, 0.25 * d) << "relative speed " << 2 * v;
    else
      EXPECT_GT(gap, 0.25 * d) << "relative speed " << 2 * v;
  }
}

}  // namespace
}  // namespace vdwgran
