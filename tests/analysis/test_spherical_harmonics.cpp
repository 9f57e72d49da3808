// Y_lm from the recurrence against the C++17 special functions and GSL.
#include <gsl/gsl_sf_legendre.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "analysis/spherical_harmonics.hpp"

namespace vdwgran::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Vec3> directions() {
  std::vector<Vec3> v = {{0, 0, 1},  {0, 0, -1}, {1, 0, 0},        {0, 1, 0},
                         {-1, 0, 0}, {1, 1, 1},  {0.3, -0.2, -0.9}};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 200; ++k) v.push_back({g(rng), g(rng), g(rng)});
  return v;
}

TEST(SphericalHarmonics, MatchesStdSphLegendre) {
  for (int l = 0; l <= 12; ++l) {
    SphericalHarmonics y(l);
    std::vector<std::complex<double>> out(l + 1);
    for (Vec3 d : directions()) {
      y.evaluate(d, out.data());
      const double theta = std::atan2(std::hypot(d.x, d.y), d.z);
      const double phi = std::atan2(d.y, d.x);
      for (int m = 0; m <= l; ++m) {
        const std::complex<double> expected =
            std::sph_legendre(l, m, theta) * std::polar(1.0, m * phi);
        EXPECT_NEAR(out[m].real(), expected.real(), 1e-12) << "l=" << l << " m=" << m;
        EXPECT_NEAR(out[m].imag(), expected.imag(), 1e-12) << "l=" << l << " m=" << m;
      }
    }
  }
}

TEST(SphericalHarmonics, MatchesGslSphPlm) {
  for (int l : {4, 6, 8}) {
    SphericalHarmonics y(l);
    std::vector<double> s(l + 1);
    for (double x : {-1.0, -0.7, -0.1, 0.0, 0.25, 0.5, 0.99, 1.0}) {
      y.reduced_legendre(x, s.data());
      for (int m = 0; m <= l; ++m) {
        const double sin_m = std::pow(std::sqrt(1.0 - x * x), m);
        EXPECT_NEAR(s[m] * sin_m, gsl_sf_legendre_sphPlm(l, m, x), 1e-12)
            << "l=" << l << " m=" << m << " x=" << x;
      }
    }
  }
}

TEST(SphericalHarmonics, ExactNextToThePole) {
  // 1e-9 rad from the pole, where cos(theta) rounds to 1: the (x + i y)/r form keeps
  // Y_11 = -sqrt(3/(8 pi)) sin(theta) e^{i phi} and Y_22 = sqrt(15/(32 pi)) sin^2 e^{2 i phi}.
  SphericalHarmonics y1(1), y2(2);
  std::complex<double> o1[2], o2[3];
  const Vec3 d{0.0, 1e-9, 1.0};
  y1.evaluate(d, o1);
  y2.evaluate(d, o2);
  EXPECT_NEAR(o1[1].imag() / 1e-9, -std::sqrt(3.0 / (8.0 * kPi)), 1e-12);
  EXPECT_NEAR(o1[1].real(), 0.0, 1e-30);
  EXPECT_NEAR(o2[2].real() / 1e-18, -std::sqrt(15.0 / (32.0 * kPi)), 1e-9);
}

TEST(SphericalHarmonics, AdditionTheoremSumIsConstant) {
  // sum_{m=-l}^{l} |Y_lm|^2 = (2l+1)/(4 pi) for every direction.
  for (int l : {4, 6}) {
    SphericalHarmonics y(l);
    std::vector<std::complex<double>> out(l + 1);
    for (Vec3 d : directions()) {
      y.evaluate(d, out.data());
      double s = std::norm(out[0]);
      for (int m = 1; m <= l; ++m) s += 2.0 * std::norm(out[m]);
      EXPECT_NEAR(s, (2 * l + 1) / (4 * kPi), 1e-13);
    }
  }
}

}  // namespace
}  // namespace vdwgran::analysis
