// Guarded numerics: the checks that stop a run (exit 3) before a wrong number is written.
// Each names the step, the particle(s), the quantity, its value and the bound it broke.
//
// The bounds (guard_limits):
//   - every position, velocity and force finite;
//   - x, y within half the skin of [0, L): positions are wrapped once at neighbour rebuilds, so
//     one further out has moved more than a box length in a step;
//   - z between the wall planes (a centre beyond a wall plane has left the box);
//   - pair overlap and wall overlap at most `max_overlap`: the larger of 0.2 d and twice the
//     overlap sqrt(2 W / k) at which the contact spring holds the vdW well depth W, capped at d/2.
//     Why 0.2 d: a head-on collision at relative speed v compresses the spring by
//     v sqrt(m_eff / k) (4.0e-5 s at the paper's m and k), so 0.2 d = 14 um takes 0.35 m/s,
//     35 times the wall's peak speed at A = 0.46 d and 23 times at A = 0.7 d; driven particles
//     do not get near it. The well term only matters for huge H_shift ("paper-printed": a pair
//     falling into the well from rest overlaps 0.21 d, the bound is then 0.43 d).
#pragma once
#include <string>

#include "sim/params.hpp"
#include "sim/simulation.hpp"

namespace vdwgran {

struct GuardLimits {
  double max_overlap;  // m, pairs and walls
  std::string why;     // how the bound was chosen, for the message
};

GuardLimits guard_limits(const Derived& derived);

// Raises SimulationError at the first violation (in particle-id order of each check).
void check_physical_state(const Simulation& sim, const GuardLimits& limits);

}  // namespace vdwgran
