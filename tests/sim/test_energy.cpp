// Energy: conservation without dissipation, and the balance E - E0 = W_walls - D with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// A few hundred particles in a 10 x 10 x 10 d box (phi = 0.2: N = 382).
const char* kGas =
    "[particles]\nfilling_fraction = 0.2\n[box]\nsize_d = [10.0, 10.0, 10.0]\n[init]\nspeed = "
    "0.01\n"
    "[run]\nseed = 7\n";

double max_relative_drift(Simulation& sim, long steps, long every) {
  const double e0 = sim.initial_energy();
  double worst = 0;
  for (long k = 1; k <= steps; ++k) {
    bool measure = k % every == 0;
    sim.step(measure);
    if (measure) {
      Thermo t = sim.thermo();
      double e = t.kinetic_energy + t.contact_energy + t.vdw_energy + t.gravity_energy;
      worst = std::max(worst, std::fabs(e - e0) / std::fabs(e0));
    }
  }
  return worst;
}

TEST(Energy, ConservedWithoutDissipation) {
  Simulation sim(
      test::scene(kGas, {"contact.restitution=1.0", "vdw.model=\"off\"", "drive.amplitude_d=0.0"}));
  ASSERT_GT(sim.derived().n_particles, 300);
  double drift = max_relative_drift(sim, 10000, 100);
  Thermo t = sim.thermo();
  std::printf("relative energy drift %.3g over 1e4 steps, %llu collisions\n", drift,
              (unsigned long long)t.collisions);
  EXPECT_GT(t.collisions, 300u);  // the test means something only if particles collide
  EXPECT_LT(drift, 1e-5) << "max |E - E0| / E0 over 1e4 steps";
  RecordProperty("energy_drift", std::to_string(drift));
}

TEST(Energy, ConservedWithShiftedVdwAndNoDissipation) {
  // The shifted law's force jumps at contact (h = 0) while its potential is continuous; the
  // drift is then first order in dt at each crossing, so the bound is looser.
  Simulation sim(test::scene(kGas, {"contact.restitution=1.0", "drive.amplitude_d=0.0"}));
  double drift = max_relative_drift(sim, 10000, 100);
  EXPECT_LT(drift, 1e-4);
}

// |E(t) - E0 - (W - D)| relative to the energy that went through the books, W + D.
double balance_error(double dt, long steps) {
  std::ostringstream set_dt;
  set_dt.precision(17);
  set_dt << "run.dt=" << dt;
  Simulation sim(test::scene(kGas, {"drive.amplitude_d=0.5", set_dt.str()}));
  double worst = 0, scale = 0;
  for (long k = 1; k <= steps; ++k) {
    bool measure = k % 200 == 0;
    sim.step(measure);
    if (measure) {
      Thermo t = sim.thermo();
      worst = std::max(worst, std::fabs(t.balance_residual));
      scale = t.wall_work + t.dissipated_energy;
    }
  }
  EXPECT_GT(sim.thermo().wall_work, 0);
  EXPECT_GT(sim.thermo().dissipated_energy, 0);
  return worst / scale;
}

TEST(Energy, BalanceClosesWithDissipationAndMovingWalls) {
  // dt = 1e-6 s for 20 ms (one period of the drive at 50 Hz): bound 1e-3 of W + D,
  // and the residual must shrink at least twofold when dt is halved (integration error).
  double coarse = balance_error(1e-6, 20000);
  double fine = balance_error(0.5e-6, 40000);
  std::printf("balance residual / (W + D): %.3g at dt = 1e-6 s, %.3g at 5e-7 s\n", coarse, fine);
  EXPECT_LT(coarse, 1e-3);
  EXPECT_LT(fine, 0.5 * coarse) << "coarse " << coarse << " fine " << fine;
  RecordProperty("balance_error_dt1e-6", std::to_string(coarse));
  RecordProperty("balance_error_dt5e-7", std::to_string(fine));
}

}  // namespace
}  // namespace vdwgran
