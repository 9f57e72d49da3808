// Numerical probes of the model: small controlled experiments whose answers are known, used
// by the tests (against the requested values) and by `make speed-vs-error` (against dt).
#pragma once
#include <string>

#include "sim/scene.hpp"

namespace vdwgran {

struct ProbeSettings {
  double dt = 1e-6;                     // s
  std::string vdw_model = "off";        // "off" | "shifted" | "hamaker"
  std::string shift_scale = "3.125e5";  // TOML value of vdw.shift_scale
  double restitution = 0.9;
};

// `phase` (the contact-onset phase) moves the start of a collision probe back by that fraction
// of the distance covered in one step, so the contact begins that fraction of a step later:
// phase 0 and 1 give the same collision one step apart, and averaging over phases in [0, 1)
// removes where within a step the contact begins from a dt comparison (`make speed-vs-error`).

// Two particles approaching head-on at relative speed 2 v from a gap of 0.5 d (+ phase 2 v dt):
// the relative speed after they separated beyond the vdW range, over 2 v (restitution of the pair).
double measured_pair_restitution(double v, const ProbeSettings& p, double phase = 0.0);
// One particle onto the bottom wall at rest, at speed v from a height of 1 d (+ phase v dt): the
// rebound speed over v.
double measured_wall_restitution(double v, const ProbeSettings& p, double phase = 0.0);
// True when a pair approaching at relative speed 2 v from just outside the vdW range
// (+ phase 2 v dt) stays bound (gap below the vdW cutoff after `seconds`).
bool pair_sticks(double v, const ProbeSettings& p, double seconds = 0.1, double phase = 0.0);
// The relative approach speed below which a pair sticks, by bisection to relative `tolerance`
// between `lo` and `hi` (0: a quarter and four times the estimate of `vdwgran info`).
double measured_capture_speed(const ProbeSettings& p, double tolerance = 1e-3, double phase = 0.0,
                              double lo = 0.0, double hi = 0.0);
// A driven gas (382 particles in a 10 x 10 x 10 d box, A = 0.5 d, initial state from `seed`) for
// `seconds`: the largest |E - E0 - (W - D)| over the run, divided by the work W injected by the
// walls.
double energy_balance_error(const ProbeSettings& p, double seconds = 0.02, int seed = 7);

}  // namespace vdwgran
