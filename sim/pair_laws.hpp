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
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <variant>

#include "sim/drive.hpp"
#include "sim/lanes.hpp"
#include "sim/state.hpp"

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

// What the van der Waals laws are built from (derive(), params.cpp).
struct VdwParameters {
  double hamaker;        // H, J
  double hamaker_shift;  // H_shift = shift_scale H, J
  double diameter;       // d, m
  double shift_c;        // c of Eq. (4)
  double saturation;     // h0 of Eq. (3), m
  double cutoff;         // h_c, m
};

// The van der Waals laws are written without branches (selects instead of ifs, every
// operation done on both sides): in the pair loop the gap h falls on either side of 0 and of
// the cutoff at random, a mispredicted branch costs more than evaluating both sides, and a
// loop whose floating-point operations are all unconditional can be vectorised.

// Eq. (4), the shifted van der Waals law (vdw.model = "shifted"), attractive:
//   |f| = H_shift d / (24 (h + d/c)^2) for 0 < h <= h_c, zero elsewhere;
//   U(h) = -H_shift d / 24 [1/(h + d/c) - 1/(h_c + d/c)], constant U(0) for h <= 0.
struct VdwShifted {
  static constexpr const char* kName = "shifted";
  static constexpr const char* kMeaning = "Eq. (4)";
  double prefactor;  // H_shift d / 24, J m
  double offset;     // d / c, m
  double cutoff;     // h_c, m
  static VdwShifted of(const VdwParameters& p) {
    return {p.hamaker_shift * p.diameter / 24.0, p.diameter / p.shift_c, p.cutoff};
  }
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
  static constexpr const char* kName = "hamaker";
  static constexpr const char* kMeaning = "Eq. (3)";
  double prefactor;   // H d / 24, J m
  double saturation;  // h0, m
  double cutoff;      // h_c, m
  static VdwHamaker of(const VdwParameters& p) {
    return {p.hamaker * p.diameter / 24.0, p.saturation, p.cutoff};
  }
  template <class R>
  ForceEnergyOf<R> eval(R h) const {
    const R zero = splat<R>(0.0), h0 = splat<R>(saturation);
    const R hs = h > h0 ? h : h0;
    const auto inside = h <= splat<R>(cutoff);
    const R attraction = prefactor / (hs * hs);
    const double tail = 1.0 / cutoff, f0 = prefactor / (saturation * saturation);
    const R plateau =
        -prefactor * (1.0 / saturation - tail) + f0 * ((h > zero ? h : zero) - saturation);
    const R well = -prefactor * (1.0 / hs - tail);
    const R energy = !inside ? zero : h > h0 ? well : plateau;
    return {((h > zero) & inside) ? attraction : zero, energy};
  }
};

// vdw.model = "off".
struct VdwOff {
  static constexpr const char* kName = "off";
  static constexpr const char* kMeaning = "none";
  static VdwOff of(const VdwParameters&) { return {}; }
  template <class R>
  ForceEnergyOf<R> eval(R) const {
    return {splat<R>(0.0), splat<R>(0.0)};
  }
};

// The van der Waals laws a scene may choose (vdw.model = kName), listed here and nowhere else:
// the scene parser, `info --schema`, derive() and the force evaluation all take them from this
// list, whose first law is the default. A new law is its struct above (kName, kMeaning, of,
// eval) and its name here, plus its test (tests/sim/test_pair_laws.cpp) and the explicit
// instantiations of the vector pair loop (pair_loop_avx2.cpp, pair_loop_avx512.cpp).
using VdwLaw = std::variant<VdwShifted, VdwHamaker, VdwOff>;

// A scene's choice of law: the index of the law in VdwLaw.
enum class VdwModel : std::size_t {};
inline constexpr std::size_t kVdwModels = std::variant_size_v<VdwLaw>;

template <class Law, std::size_t I = 0>
constexpr VdwModel vdw_model_of() {
  static_assert(I < kVdwModels, "not a law of VdwLaw");
  if constexpr (std::is_same_v<Law, std::variant_alternative_t<I, VdwLaw>>)
    return VdwModel{I};
  else
    return vdw_model_of<Law, I + 1>();
}

// Each law's kName and kMeaning, in the list's order.
struct VdwText {
  const char *name, *meaning;
};
namespace detail {
template <std::size_t... I>
constexpr std::array<VdwText, sizeof...(I)> vdw_texts(std::index_sequence<I...>) {
  return {{{std::variant_alternative_t<I, VdwLaw>::kName,
            std::variant_alternative_t<I, VdwLaw>::kMeaning}...}};
}
}  // namespace detail
inline constexpr std::array<VdwText, kVdwModels> kVdwTexts =
    detail::vdw_texts(std::make_index_sequence<kVdwModels>{});

// The law a model names, built from the scene's parameters.
template <std::size_t I = 0>
VdwLaw make_vdw_law(VdwModel model, const VdwParameters& p) {
  using Law = std::variant_alternative_t<I, VdwLaw>;
  if constexpr (I + 1 < kVdwModels)
    if (std::size_t(model) != I) return make_vdw_law<I + 1>(model, p);
  return VdwLaw(std::in_place_index<I>, Law::of(p));
}

// Eq. (5), a flat wall: overlap zeta = d/2 - |z_w - z_i| > 0,
//   f = [delta k zeta + gamma_w (v_w - v_i) . z] z,  delta = +1 bottom wall, -1 top wall,
//   U = k zeta^2 / 2. Returns the z component of the force on the particle.
struct WallLaw {
  double k;       // N/m
  double gamma;   // kg/s
  double radius;  // d/2, m
  // side = +1 for the bottom wall (pushes up), -1 for the top wall.
  ForceEnergy eval(double z_particle, double z_wall, double side, double vz_rel_wall) const {
    double zeta = radius - std::fabs(z_wall - z_particle);
    if (zeta <= 0.0) return {0.0, 0.0};
    return {side * k * zeta - gamma * vz_rel_wall, 0.5 * k * zeta * zeta};
  }
};

// Both walls on a particle at height z whose (predicted) vertical velocity is vz: the bottom
// wall pushes up, the top one down; only a particle within d/2 of a wall feels it. Returns the
// z force. Adds to `sums` (BlockSums) each touched wall's energy (kEnergy) and dashpot loss
// gamma_w slip^2, bottom before top, and the walls' power on the particle; sets bits 0
// (bottom) and 1 (top) of `touching` for the walls touched.
template <bool kEnergy, class Sums>
inline double wall_force(const WallLaw& law, const WallState& w, double z, double vz, Sums& sums,
                         std::uint8_t& touching) {
  double force = 0;
  if (z < w.z_bottom + law.radius || z > w.z_top - law.radius) {
    const double slip = vz - w.velocity;
    if (z < w.z_bottom + law.radius) {
      const ForceEnergy bottom = law.eval(z, w.z_bottom, +1.0, slip);
      force += bottom.force;
      if constexpr (kEnergy) sums.contact_energy += bottom.energy;
      sums.wall_loss += law.gamma * slip * slip;
      touching |= 1;
    }
    if (z > w.z_top - law.radius) {
      const ForceEnergy top = law.eval(z, w.z_top, -1.0, slip);
      force += top.force;
      if constexpr (kEnergy) sums.contact_energy += top.energy;
      sums.wall_loss += law.gamma * slip * slip;
      touching |= 2;
    }
    sums.wall_power += force * w.velocity;
  }
  return force;
}

// A particle's ContactState with each wall (bits 0-1 bottom, 2-3 top) after an evaluation
// that found it touching the walls in `touching` (as wall_force sets it), from `was`. As for
// pairs, a wall contact counts (into `new_contacts`) when it touches from kSeparated, and it is
// separated only beyond the gap (see kSeparationGap_d). Nothing changes for a particle that
// touches no wall now and did not before (most: the force pass skips them with a branch that
// predicts).
inline std::uint8_t next_wall_states(std::uint8_t was, std::uint8_t touching, double z,
                                     const WallState& w, double radius, double gap,
                                     std::uint64_t& new_contacts) {
  const std::uint8_t was_bottom = was & 3, was_top = was >> 2;
  const bool touch_bottom = (touching & 1) != 0, touch_top = (touching & 2) != 0;
  new_contacts += std::uint64_t(touch_bottom & (was_bottom == kSeparated)) +
                  std::uint64_t(touch_top & (was_top == kSeparated));
  const bool beyond_bottom = z > w.z_bottom + radius + gap;
  const bool beyond_top = z < w.z_top - radius - gap;
  return std::uint8_t(
      next_contact_state<unsigned>(was_bottom, contact_now(touch_bottom, beyond_bottom)) |
      next_contact_state<unsigned>(was_top, contact_now(touch_top, beyond_top)) << 2);
}

}  // namespace vdwgran
