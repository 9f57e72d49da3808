// Numerical probes of the model: small controlled experiments whose answers are known, used
// by the tests (against the requested values) and by `make speed-vs-error` (against dt).
#pragma once
#include <string>

#include "sim/scene.hpp"

namespace vdwgran {

struct ProbeSettings {
  double dt = 1e-6;                    // s
  std::string vdw_model = "off";       // "off" | "shifted" | "hamaker"
  std::string shift_scale = "3.125e5";  // TOML value of vdw.shift_scale
  double restitution = 0.9;
};

// Two particles approaching head-on at relative speed 2 v from a gap of 0.5 d: the relative
// speed after they separated beyond the vdW range, over 2 v (restitution of the pair).
double measured_pair_restitution(double v, const ProbeSettings& p);
// One particle onto the bottom wall at rest, at speed v: the rebound speed over v.
double measured_wall_restitution(double v, const ProbeSettings& p);
// True when a pair approaching at relative speed 2 v stays bound (gap below the vdW cutoff
// after `seconds`).
bool pair_sticks(double v, const ProbeSettings& p, double seconds = 0.1);
// The relative approach speed below which a pair sticks, by bisection to relative `tolerance`.
double measured_capture_speed(const ProbeSettings& p, double tolerance = 1e-3);
// A driven gas (382 particles in a 10 x 10 x 10 d box, A = 0.5 d) for `seconds`: the largest
// |E - E0 - (W - D)| over the run, divided by the work W injected by the walls.
double energy_balance_error(const ProbeSettings& p, double seconds = 0.02);

}  // namespace vdwgran
