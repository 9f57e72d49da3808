#include "sim/guards.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sim/drive.hpp"
#include "sim/error.hpp"

namespace vdwgran {
namespace {

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

GuardLimits guard_limits(const Derived& dv) {
  const double d = dv.diameter;
  const double well = std::sqrt(2.0 * dv.well_depth / dv.contact.k);  // k delta^2 / 2 = W
  const double bound = std::min(0.5 * d, std::max(0.2 * d, 2.0 * well));
  std::string why =
      bound == 0.2 * d
          ? "0.2 d, 35x the compression of a head-on hit at the wall's peak speed"
          : "twice the overlap sqrt(2 W/k) = " + g(well / d) + " d that holds the vdW well";
  if (bound == 0.5 * d) why = "d/2, the largest overlap with a meaningful contact normal";
  return {bound, why};
}

void check_physical_state(const Simulation& sim, const GuardLimits& limits) {
  const State& s = sim.state();
  const Derived& dv = sim.derived();
  const double d = dv.diameter, r = 0.5 * d, lx = dv.box[0], ly = dv.box[1];
  const WallState w = Drive(sim.scene()).at(sim.time());
  const std::vector<std::uint32_t> slot = s.slots();
  auto fail = [&](const std::string& what) {
    throw SimulationError("step " + std::to_string(s.step) + " (t = " + g(sim.time()) +
                          " s): " + what);
  };

  for (std::uint32_t id = 0; id < slot.size(); ++id) {
    const std::size_t i = slot[id];
    for (const ParticleField& p : kParticleFields)
      if (const double v = (s.*p.array)[i]; !std::isfinite(v))
        fail("particle " + std::to_string(id) + " has " + p.name + " = " + g(v) + " " + p.unit +
             " (not finite); the time step run.dt = " + g(sim.scene().dt) +
             " s may be too large for the forces");
  }
  // Positions are wrapped at neighbour rebuilds only, and a rebuild follows any move of more
  // than half the skin: a particle further out than that has crossed a box length in a step.
  const double slack = 0.5 * sim.scene().skin_d * d * (1 + 1e-9);
  for (std::uint32_t id = 0; id < slot.size(); ++id) {
    const std::size_t i = slot[id];
    if (!(s.x[i] >= -slack && s.x[i] < lx + slack) || !(s.y[i] >= -slack && s.y[i] < ly + slack))
      fail("particle " + std::to_string(id) + " left the periodic box: (x, y) = (" + g(s.x[i] / d) +
           ", " + g(s.y[i] / d) + ") d, box " + g(lx / d) + " x " + g(ly / d) +
           " d: it moved more than a box length in one step (speed " +
           g(std::sqrt(s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i])) + " m/s)");
    if (s.z[i] < w.z_bottom || s.z[i] > w.z_top)
      fail("particle " + std::to_string(id) + " left the box through the " +
           (s.z[i] < w.z_bottom ? "bottom" : "top") + " wall: z = " + g(s.z[i] / d) +
           " d, walls at " + g(w.z_bottom / d) + " and " + g(w.z_top / d) +
           " d (vz = " + g(s.vz[i]) + " m/s, wall speed " + g(w.velocity) + " m/s)");
  }
  const double bound = limits.max_overlap;
  for (std::uint32_t id = 0; id < slot.size(); ++id) {
    const std::size_t i = slot[id];
    const double bottom = r - (s.z[i] - w.z_bottom), top = r - (w.z_top - s.z[i]);
    if (std::max(bottom, top) > bound)
      fail("particle " + std::to_string(id) + " overlaps the " + (bottom > top ? "bottom" : "top") +
           " wall by " + g(std::max(bottom, top) / d) + " d, beyond the physical bound " +
           g(bound / d) + " d (" + limits.why + "); vz = " + g(s.vz[i]) + " m/s");
  }
  // Pairs through the neighbour list: every pair closer than reach + skin is listed.
  const NeighbourList& list = sim.neighbours();
  double worst = 0;
  std::size_t wi = 0, wj = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t e = list.first(i); e < list.first(i + 1); ++e) {
      const std::size_t j = list.partner(e);
      const double dx = PeriodicBox::wrap_delta(s.x[j] - s.x[i], lx);
      const double dy = PeriodicBox::wrap_delta(s.y[j] - s.y[i], ly);
      const double dz = s.z[j] - s.z[i];
      const double overlap = d - std::sqrt(dx * dx + dy * dy + dz * dz);
      if (overlap > worst) worst = overlap, wi = i, wj = j;
    }
  if (worst > bound) {
    std::uint32_t a = std::min(s.id[wi], s.id[wj]), b = std::max(s.id[wi], s.id[wj]);
    const std::size_t i = slot[a], j = slot[b];
    const double vn = std::sqrt((s.vx[j] - s.vx[i]) * (s.vx[j] - s.vx[i]) +
                                (s.vy[j] - s.vy[i]) * (s.vy[j] - s.vy[i]) +
                                (s.vz[j] - s.vz[i]) * (s.vz[j] - s.vz[i]));
    fail("particles " + std::to_string(a) + " and " + std::to_string(b) + " overlap by " +
         g(worst / d) + " d, beyond the physical bound " + g(bound / d) + " d (" + limits.why +
         "); relative speed " + g(vn) + " m/s");
  }
}

}  // namespace vdwgran
