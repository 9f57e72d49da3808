// Spherical harmonics Y_lm for m = 0..l, evaluated from a bond vector without trigonometry.
//
// Y_lm(theta, phi) = S_lm(cos theta) (sin theta e^{i phi})^m, where S_lm is the fully
// normalised associated Legendre function divided by (1 - x^2)^{m/2} (Condon-Shortley phase
// included). S_lm follows from the standard stable three-term recurrence in l at fixed m:
//   S_00 = 1/sqrt(4 pi),  S_mm = -sqrt((2m+1)/(2m)) S_{m-1,m-1},
//   S_{m+1,m} = x sqrt(2m+3) S_mm,
//   S_lm = a_lm (x S_{l-1,m} - b_lm S_{l-2,m}),
//   a_lm = sqrt((4l^2-1)/(l^2-m^2)),  b_lm = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1)).
// Removing the (1 - x^2)^{m/2} factor keeps the poles exact; sin theta e^{i phi} is
// (x + i y)/r. Y_{l,-m} = (-1)^m conj(Y_lm) is not stored.
#pragma once
#include <complex>
#include <vector>

#include "analysis/geometry.hpp"

namespace vdwgran::analysis {

class SphericalHarmonics {
 public:
  explicit SphericalHarmonics(int l);
  int degree() const { return l_; }

  // Y_lm for m = 0..l of the direction of bond (must be non-zero) into out[0..l].
  void evaluate(Vec3 bond, std::complex<double>* out) const;

  // Normalised associated Legendre S_lm(x) (see above), m = 0..l, into out[0..l].
  void reduced_legendre(double x, double* out) const;

 private:
  int l_;
  std::vector<double> s_mm_;   // S_mm, m = 0..l
  std::vector<double> a_, b_;  // a_lm, b_lm per (l', m) for l' <= l, row-major
};

}  // namespace vdwgran::analysis
