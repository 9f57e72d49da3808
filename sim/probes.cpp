#include "sim/probes.hpp"

#include <cmath>

#include "sim/simulation.hpp"

namespace vdwgran {
namespace {

std::string num(double v) { return toml_number(v); }

constexpr double p_cutoff_d = 0.25;  // vdw.cutoff_d of the probes (the scene default)

// The probes keep the scene's default diameter, so a start offset in metres is this many d.
double in_diameters(double metres) { return metres / Scene{}.diameter; }

std::string common(const ProbeSettings& p) {
  return "[contact]\nrestitution = " + num(p.restitution) + "\n[vdw]\nmodel = \"" + p.vdw_model +
         "\"\nshift_scale = " + p.shift_scale + "\n[run]\ndt = " + num(p.dt) + "\n";
}

// Two particles on the x axis at a gap of `gap_d` diameters, approaching at relative speed 2 v.
Scene pair_scene(double v, const ProbeSettings& p, double gap_d = 0.5) {
  return parse_scene_text(
      "[box]\nsize_d = [12.0, 5.0, 5.0]\n[drive]\namplitude_d = 0.0\n[init]\nmode = \"explicit\"\n"
      "positions_d = [[4.0, 2.5, 2.5], [" +
          num(5.0 + gap_d) + ", 2.5, 2.5]]\nvelocities = [[" + num(v) + ", 0, 0], [" + num(-v) +
          ", 0, 0]]\n" + common(p),
      "<pair probe>");
}

struct Pair {
  double gap, relative_speed;  // m, m/s (positive: separating)
};
Pair pair_of(const Simulation& sim) {
  const State& s = sim.state();
  const auto slot = s.slots();
  const double d = sim.derived().diameter;
  return {s.x[slot[1]] - s.x[slot[0]] - d, s.vx[slot[1]] - s.vx[slot[0]]};
}

}  // namespace

double measured_pair_restitution(double v, const ProbeSettings& p, double phase) {
  Simulation sim(pair_scene(v, p, 0.5 + in_diameters(phase * 2 * v * p.dt)));
  const double d = sim.derived().diameter, range = sim.derived().cutoff;
  bool touched = false;
  for (long k = 0; k < 100000000; ++k) {
    sim.step(false);
    Pair q = pair_of(sim);
    touched |= q.gap < 0;
    if (touched && q.gap > range + 0.05 * d) return q.relative_speed / (2 * v);
    if (touched && q.relative_speed < 0 && q.gap > 0) return 0.0;  // captured: it came back
  }
  return NAN;
}

double measured_wall_restitution(double v, const ProbeSettings& p, double phase) {
  const double height_d = 1.0 + in_diameters(phase * v * p.dt);
  Simulation sim(parse_scene_text(
      "[box]\nsize_d = [8.0, 8.0, 6.0]\n[drive]\namplitude_d = 0.0\n[init]\n"
      "mode = \"explicit\"\npositions_d = [[4.0, 4.0, " +
          num(height_d) + "]]\nvelocities = [[0, 0, " + num(-v) + "]]\n" + common(p),
      "<wall probe>"));
  const double d = sim.derived().diameter;
  bool touched = false;
  for (long k = 0; k < 100000000; ++k) {
    sim.step(false);
    const double z = sim.state().z[0];
    touched |= z < 0.5 * d;
    if (touched && z > 0.7 * d) return sim.state().vz[0] / v;
  }
  return NAN;
}

bool pair_sticks(double v, const ProbeSettings& p, double seconds, double phase) {
  // Start just outside the vdW range, and leave time to arrive and then `seconds` to escape.
  const double gap_d = 1.05 * p_cutoff_d + in_diameters(phase * 2 * v * p.dt);
  Simulation sim(pair_scene(v, p, gap_d));
  const long steps = std::lround((gap_d * sim.derived().diameter / (2 * v) + seconds) / p.dt);
  for (long k = 0; k < steps; ++k) {
    sim.step(false);
    if (pair_of(sim).gap > 0.5 * sim.derived().diameter + sim.derived().cutoff)
      return false;  // escaped
  }
  return pair_of(sim).gap < sim.derived().cutoff;
}

double measured_capture_speed(const ProbeSettings& p, double tolerance, double phase, double lo,
                              double hi) {
  const double estimate = derive(pair_scene(0.0, p)).capture_speed;  // relative speeds
  if (lo <= 0) lo = 0.25 * estimate;
  if (hi <= 0) hi = 4.0 * estimate;
  const auto sticks = [&](double relative_speed) {
    return pair_sticks(0.5 * relative_speed, p, 0.1, phase);
  };
  if (!sticks(lo) || sticks(hi)) return NAN;
  while (hi - lo > tolerance * lo) {
    const double mid = 0.5 * (lo + hi);
    (sticks(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double energy_balance_error(const ProbeSettings& p, double seconds, int seed) {
  Simulation sim(
      parse_scene_text("[particles]\nfilling_fraction = 0.2\n[box]\nsize_d = [10.0, 10.0, 10.0]\n"
                       "[drive]\namplitude_d = 0.5\n[init]\nspeed = 0.01\n" +
                           common(p) + "seed = " + std::to_string(seed) + "\n",
                       "<balance probe>"));
  const long steps = std::lround(seconds / p.dt), every = std::max(1L, steps / 100);
  double worst = 0;
  for (long k = 1; k <= steps; ++k) {
    const bool measure = k % every == 0 || k == steps;
    sim.step(measure);
    if (measure) worst = std::max(worst, std::fabs(sim.thermo().balance_residual));
  }
  return worst / sim.thermo().wall_work;
}

}  // namespace vdwgran
