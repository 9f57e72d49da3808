#include "analysis/spherical_harmonics.hpp"

#include <cmath>
#include <stdexcept>

namespace vdwgran::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

SphericalHarmonics::SphericalHarmonics(int l) : l_(l) {
  if (l < 0 || l > 64) throw std::invalid_argument("spherical harmonic degree out of 0..64");
  s_mm_.resize(l + 1);
  s_mm_[0] = 1.0 / std::sqrt(4.0 * kPi);
  for (int m = 1; m <= l; ++m) s_mm_[m] = -std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * s_mm_[m - 1];
  a_.assign((l + 1) * (l + 1), 0.0);
  b_.assign((l + 1) * (l + 1), 0.0);
  for (int ll = 2; ll <= l; ++ll) {
    for (int m = 0; m <= ll - 2; ++m) {
      const double l2 = double(ll) * ll, m2 = double(m) * m, lm1 = ll - 1.0;
      a_[ll * (l + 1) + m] = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
      b_[ll * (l + 1) + m] = std::sqrt((lm1 * lm1 - m2) / (4.0 * lm1 * lm1 - 1.0));
    }
  }
}

void SphericalHarmonics::reduced_legendre(double x, double* out) const {
  const int l = l_;
  for (int m = 0; m <= l; ++m) {
    // Climb from S_mm to S_lm at fixed m.
    double s_prev2 = s_mm_[m];
    if (m == l) {
      out[m] = s_prev2;
      continue;
    }
    double s_prev1 = x * std::sqrt(2.0 * m + 3.0) * s_prev2;
    for (int ll = m + 2; ll <= l; ++ll) {
      const double s = a_[ll * (l + 1) + m] * (x * s_prev1 - b_[ll * (l + 1) + m] * s_prev2);
      s_prev2 = s_prev1;
      s_prev1 = s;
    }
    out[m] = s_prev1;
  }
}

void SphericalHarmonics::evaluate(Vec3 bond, std::complex<double>* out) const {
  const double r = norm(bond);
  double s[65];
  reduced_legendre(bond.z / r, s);
  const std::complex<double> sin_e_iphi(bond.x / r, bond.y / r);
  std::complex<double> power(1.0, 0.0);
  for (int m = 0; m <= l_; ++m) {
    out[m] = s[m] * power;
    power *= sin_e_iphi;
  }
}

}  // namespace vdwgran::analysis
