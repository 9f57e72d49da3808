// Force laws against hand-computed values, and force = -dU/dr by finite difference.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/pair_laws.hpp"
#include "sim/params.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

constexpr double d = 70e-6, H = 8.0e-20;

// Central difference of U at h, compared with the law's force. The force on i along n is
// +dU/dh (pulling i towards j lowers U when dU/dh > 0), since h = r - d.
template <class Law>
void expect_force_is_gradient(const Law& law, double h, double rel) {
  double step = 1e-6 * std::max(std::fabs(h), 1e-9);
  double dudh = (law.eval(h + step).energy - law.eval(h - step).energy) / (2 * step);
  EXPECT_NEAR(law.eval(h).force, dudh, rel * std::fabs(dudh)) << "at h = " << h;
}

// The contact law as a function of the gap h = -delta, to share the gradient check.
struct ElasticContactOfGap {
  ContactLaw law;
  ForceEnergy eval(double h) const { return law.eval(-h, 0.0); }
};

TEST(PairLaws, DampingAndContactTimeMatchPhysicsMd) {
  Derived dv = derive(test::scene(""));
  // m = rho pi d^3 / 6 = 8900 * pi * (70e-6)^3 / 6
  EXPECT_NEAR(dv.mass, 8900.0 * M_PI * 343e-15 / 6.0, 1e-22);
  EXPECT_NEAR(dv.mass, 1.598e-9, 0.001e-9);
  // gamma = 2 sqrt(k m_eff) (-ln eps) / sqrt(pi^2 + ln^2 eps); PHYSICS.md: 1.340e-6, 1.895e-6 kg/s
  EXPECT_NEAR(dv.gamma_pair, 1.340e-6, 0.001e-6);
  EXPECT_NEAR(dv.gamma_wall, 1.895e-6, 0.001e-6);
  EXPECT_NEAR(dv.contact_time_pair, 1.257e-4, 0.001e-4);
  EXPECT_NEAR(dv.contact_time_wall, 1.777e-4, 0.001e-4);
  EXPECT_EQ(dv.n_particles, 22613);  // round(0.20 * 113063.7)
}

TEST(PairLaws, ContactHandComputed) {
  ContactLaw c{0.5, 1.34e-6};
  // delta = 1e-6 m, approaching at vn = -0.01 m/s: f = -0.5e-6 + 1.34e-6 * (-0.01) = -5.134e-7 N
  ForceEnergy f = c.eval(1e-6, -0.01);
  EXPECT_DOUBLE_EQ(f.force, -0.5e-6 - 1.34e-8);
  EXPECT_DOUBLE_EQ(f.energy, 0.5 * 0.5 * 1e-12);
  EXPECT_DOUBLE_EQ(c.dissipation_rate(-0.01), 1.34e-10);
  ElasticContactOfGap elastic{{0.5, 0.0}};
  for (double delta : {1e-8, 3e-7, 2e-6}) expect_force_is_gradient(elastic, -delta, 1e-6);
}

TEST(PairLaws, ShiftedVdwHandComputed) {
  double hs = 3.125e5 * H;  // 2.5e-14 J
  VdwShifted v{hs * d / 24, d / 8.0, 0.25 * d};
  // h = 0.1 d: |f| = 2.5e-14 * 70e-6 / (24 (7e-6 + 8.75e-6)^2) = 2.939447e-10 N
  double h = 0.1 * d;
  EXPECT_NEAR(v.eval(h).force, 2.5e-14 * 70e-6 / (24 * std::pow(7e-6 + 8.75e-6, 2)), 1e-20);
  EXPECT_NEAR(v.eval(h).force, 2.939447e-10, 1e-15);
  EXPECT_GT(v.eval(h).force, 0);  // attractive
  // Well depth U(0) = -(H_s/24)(c - 1/(0.25 + 1/c)) = -5.5556e-15 J
  EXPECT_NEAR(v.eval(0.0).energy, -2.5e-14 / 24 * (8.0 - 1.0 / 0.375), 1e-27);
  EXPECT_DOUBLE_EQ(v.eval(-1e-7).force, 0.0);                  // Theta(h)
  EXPECT_DOUBLE_EQ(v.eval(-1e-7).energy, v.eval(0.0).energy);  // continuous through contact
  EXPECT_DOUBLE_EQ(v.eval(0.2501 * d).force, 0.0);             // cutoff
  EXPECT_NEAR(v.eval(0.25 * d).energy, 0.0, 1e-30);
  for (double x : {0.01, 0.05, 0.1, 0.2, 0.24}) expect_force_is_gradient(v, x * d, 1e-6);
}

TEST(PairLaws, HamakerVdwHandComputed) {
  VdwHamaker v{H * d / 24, 1e-9, 0.25 * d};
  // h = 0.1 d: |f| = 8e-20 * 70e-6 / (24 * (7e-6)^2) = 4.7619e-12 N
  EXPECT_NEAR(v.eval(0.1 * d).force, 8e-20 * 70e-6 / (24 * 49e-12), 1e-24);
  // saturated below h0 = 1 nm: H d / (24 h0^2) = 2.3333e-4 N
  EXPECT_NEAR(v.eval(0.5e-9).force, 8e-20 * 70e-6 / (24 * 1e-18), 1e-15);
  EXPECT_DOUBLE_EQ(v.eval(0.5e-9).force, v.eval(1e-9).force);
  EXPECT_DOUBLE_EQ(v.eval(-1e-9).force, 0.0);
  EXPECT_DOUBLE_EQ(v.eval(0.26 * d).force, 0.0);
  for (double x : {2e-9, 1e-8, 1e-7, 1e-6, 1e-5}) expect_force_is_gradient(v, x, 1e-5);
  expect_force_is_gradient(v, 0.5e-9, 1e-6);  // the linear continuation below h0
}

TEST(PairLaws, WallHandComputed) {
  WallLaw w{0.5, 1.895e-6, 35e-6};
  // Bottom wall at 0, particle at z = 34e-6: zeta = 1e-6, moving down at 0.01 onto a wall at rest:
  // f = +0.5e-6 - 1.895e-6 * (-0.01) = 5.1895e-7 N (up)
  ForceEnergy b = w.eval(34e-6, 0.0, +1.0, -0.01);
  EXPECT_NEAR(b.force, 0.5e-6 + 1.895e-8, 1e-12 * b.force);  // zeta = 35e-6 - 34e-6 is inexact
  EXPECT_NEAR(b.energy, 0.25e-12, 1e-11 * b.energy);
  // Top wall at 1e-3, particle 1e-6 inside: pushes down.
  ForceEnergy t = w.eval(1e-3 - 34e-6, 1e-3, -1.0, 0.0);
  EXPECT_NEAR(t.force, -0.5e-6, 1e-18);
  EXPECT_DOUBLE_EQ(w.eval(36e-6, 0.0, +1.0, -0.01).force, 0.0);  // no contact
  // -dU/dz by finite difference (no dashpot)
  WallLaw el{0.5, 0.0, 35e-6};
  double z = 34.2e-6, s = 1e-12;
  double dudz = (el.eval(z + s, 0, 1, 0).energy - el.eval(z - s, 0, 1, 0).energy) / (2 * s);
  EXPECT_NEAR(el.eval(z, 0, 1, 0).force, -dudz, 1e-6 * std::fabs(dudz));
}

TEST(PairLaws, EnergyShiftScaleReproducesPhysicsMd) {
  // shift_scale = "energy": H_shift / H = 2.62e4 (PHYSICS.md table), closed form
  // d (2/h0 - 1/h_c) / (c - d/(h_c + d/c)) = 70e-6 (2e9 - 57142.9) / 5.3333 = 26249.25
  Derived dv = derive(test::scene("[vdw]\nshift_scale = \"energy\"\n"));
  EXPECT_NEAR(dv.shift_scale, 70e-6 * (2e9 - 1.0 / 17.5e-6) / (8.0 - 1.0 / 0.375), 1e-3);
  EXPECT_NEAR(dv.shift_scale, 2.62e4, 0.01e4);
  // The quadrature against the closed forms.
  EXPECT_NEAR(hamaker_well_energy_quadrature(H, d, 1e-9, 0.25 * d),
              hamaker_well_energy_closed(H, d, 1e-9, 0.25 * d),
              1e-10 * hamaker_well_energy_closed(H, d, 1e-9, 0.25 * d));
  EXPECT_NEAR(shifted_well_energy_quadrature(2.5e-14, d, 8.0, 0.25 * d),
              shifted_well_energy_closed(2.5e-14, d, 8.0, 0.25 * d), 1e-10 * 5.5556e-15);
  // The equal-energy law has the same well as the original one.
  EXPECT_NEAR(dv.well_depth, hamaker_well_energy_closed(H, d, 1e-9, 0.25 * d),
              1e-9 * dv.well_depth);
  EXPECT_NEAR(dv.well_depth, 4.67e-16, 0.01e-16);
  Derived printed = derive(test::scene("[vdw]\nshift_scale = \"paper-printed\"\n"));
  EXPECT_DOUBLE_EQ(printed.shift_scale, 3.125e9);
  EXPECT_NEAR(printed.well_depth, 5.6e-11, 0.05e-11);
}

}  // namespace
}  // namespace vdwgran
