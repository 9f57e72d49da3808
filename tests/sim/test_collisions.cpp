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
         "\n[vdw]\nmodel = \"" + vdw + "\"\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\n" +
         "positions_d = [[4.0, 2.5, 2.5], [5.5, 2.5, 2.5]]\nvelocities = [[" + num(v) + ", 0, 0], [" +
         num(-v) + ", 0, 0]]\n[run]\ndt = " + num(dt) + "\n";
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
  EXPECT_NEAR(measured_pair_restitution(0.001, 0.9, 1e-6), measured_pair_restitution(0.05, 0.9, 1e-6), 2e-3);
}

TEST(Collisions, WallRestitutionAtPaperTimeStep) {
  double eps = measured_wall_restitution(0.01, 0.9, 1e-6);
  EXPECT_NEAR(eps, 0.9, 2e-3) << "measured " << eps;
  double coarse = std::fabs(measured_wall_restitution(0.01, 1.0, 1e-6) - 1.0);
  double fine = std::fabs(measured_wall_restitution(0.01, 1.0, 0.5e-6) - 1.0);
  EXPECT_LT(coarse, 2e-4);
  EXPECT_LT(fine, coarse / 3) << "coarse " << coarse << " fine " << fine;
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
  const double measured = measured_capture_speed(p, 0.02), estimate = derive(test::scene("")).capture_speed;
  EXPECT_NEAR(measured, estimate, 0.3 * estimate) << "measured " << measured << " estimate " << estimate;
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
    if (factor < 1) EXPECT_LT(gap, 0.25 * d) << "relative speed " << 2 * v;
    else EXPECT_GT(gap, 0.25 * d) << "relative speed " << 2 * v;
  }
}

}  // namespace
}  // namespace vdwgran
