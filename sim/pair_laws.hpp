// The force laws of the model as small pure functions (PHYSICS.md "Forces", paper Eqs. 2-5).
//
// Units: SI throughout (m, s, kg, N, J). Sign convention for pair laws: the returned scalar
// `force` acts on particle i along n = (r_j - r_i)/|r_j - r_i|, so a positive value pulls i
// towards j (attraction) and a negative one pushes it away. Each law also returns its
// potential energy, zero beyond its range, so that force = -dU/dr (tested by finite difference).
//
// The pair laws are templates over their number type R: double for one pair, or the lanes of a
// vector for the vectorised pair loop (lanes.hpp), with the same operations on each lane.
#pragma once
#include <cmath>

#include "sim/lanes.hpp"

namespace vdwgran {

template <class R>
struct ForceEnergyOf {
  R force;   // N, along n on particle i (pair laws) or along +z (walls)
  R energy;  // J
};
using ForceEnergy = ForceEnergyOf<double>;

// Eq. (2): linear spring-dashpot for overlap delta = d - |r_ij| > 0.
//   f_i = [-k delta + gamma (v_ij . n)] n,   U = k delta^2 / 2.
// `vn` = (v_j - v_i) . n, negative when approaching; the dashpot opposes it.
struct ContactLaw {
  double k;      // N/m
  double gamma;  // kg/s
  template <class R>
  ForceEnergyOf<R> eval(R delta, R vn) const {
    return {-k * delta + gamma * vn, 0.5 * k * delta * delta};
  }
  // Power taken by the dashpot, gamma vn^2 >= 0.
  template <class R>
  R dissipation_rate(R vn) const {
    return gamma * vn * vn;
  }
};

// The van der Waals laws are written without branches (selects instead of ifs, every
// operation done on both sides): in the pair loop the gap h falls on either side of 0 and of
// the cutoff at random, a mispredicted branch costs more than evaluating both sides, and a
// loop whose floating-point operations are all unconditional can be vectorised.

// Eq. (4), the shifted van der Waals law (vdw.model = "shifted"), attractive:
//   |f| = H_shift d / (24 (h + d/c)^2) for 0 < h <= h_c, zero elsewhere;
//   U(h) = -H_shift d / 24 [1/(h + d/c) - 1/(h_c + d/c)], constant U(0) for h <= 0.
struct VdwShifted {
  double prefactor;  // H_shift d / 24, J m
  double offset;     // d / c, m
  double cutoff;     // h_c, m
  template <class R>
  ForceEnergyOf<R> eval(R h) const {
    const R zero = splat<R>(0.0);
    const R s = 1.0 / ((h > zero ? h : zero) + offset);
    const auto inside = h <= splat<R>(cutoff);
    const R attraction = prefactor * s * s, well = -prefactor * (s - 1.0 / (cutoff + offset));
    return {((h > zero) & inside) ? attraction : zero, inside ? well : zero};
  }
};

// Eq. (3), the original Hamaker law (vdw.model = "hamaker"), attractive, saturated below h0:
//   |f| = H d / (24 h^2) for h0 < h <= h_c, H d / (24 h0^2) for 0 < h <= h0, zero elsewhere;
//   U(h) = -H d / 24 (1/h - 1/h_c) above h0, continued linearly below h0, constant for h <= 0.
struct VdwHamaker {
  double prefactor;   // H d / 24, J m
  double saturation;  // h0, m
  double cutoff;      // h_c, m
  template <class R>
  ForceEnergyOf<R> eval(R h) const {
    const R zero = splat<R>(0.0), h0 = splat<R>(saturation);
    const R hs = h > h0 ? h : h0;
    const auto inside = h <= splat<R>(cutoff);
    const R attraction = prefactor / (hs * hs);
    const double tail = 1.0 / cutoff, f0 = prefactor / (saturation * saturation);
    const R plateau = -prefactor * (1.0 / saturation - tail) + f0 * ((h > zero ? h : zero) - saturation);
    const R well = -prefactor * (1.0 / hs - tail);
    const R energy = !inside ? zero : h > h0 ? well : plateau;
    return {((h > zero) & inside) ? attraction : zero, energy};
  }
};

// vdw.model = "off".
struct VdwOff {
  template <class R>
  ForceEnergyOf<R> eval(R) const {
    return {splat<R>(0.0), splat<R>(0.0)};
  }
};

// Eq. (5), a flat wall: overlap zeta = d/2 - |z_w - z_i| > 0,
//   f = [delta k zeta + gamma_w (v_w - v_i) . z] z,  delta = +1 bottom wall, -1 top wall,
//   U = k zeta^2 / 2. Returns the z component of the force on the particle.
struct WallLaw {
  double k;      // N/m
  double gamma;  // kg/s
  double radius;  // d/2, m
  // side = +1 for the bottom wall (pushes up), -1 for the top wall.
  ForceEnergy eval(double z_particle, double z_wall, double side, double vz_rel_wall) const {
    double zeta = radius - std::fabs(z_wall - z_particle);
    if (zeta <= 0.0) return {0.0, 0.0};
    return {side * k * zeta - gamma * vz_rel_wall, 0.5 * k * zeta * zeta};
  }
};

}  // namespace vdwgran
