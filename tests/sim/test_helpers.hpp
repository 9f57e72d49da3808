// Small scenes for the physics tests, built through the scene parser.
#pragma once
#include <sstream>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/simulation.hpp"

namespace vdwgran::test {

// A double as a TOML float that reads back to the same bits (".0" added to whole numbers).
inline std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  std::string s = os.str();
  return s.find_first_of(".e") == std::string::npos ? s + ".0" : s;
}

// A scene from TOML text plus --set style overrides.
inline Scene scene(const std::string& toml, const std::vector<std::string>& overrides = {}) {
  return parse_scene_text(toml, "<test>", overrides);
}

// One particle by its permanent id (storage is re-ordered at neighbour rebuilds).
struct Particle {
  double x, y, z, vx, vy, vz;
};
inline Particle particle(const Simulation& sim, std::uint32_t id) {
  const State& s = sim.state();
  std::size_t i = s.slots()[id];
  return {s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i]};
}

// Runs until `done(sim)` or `max_steps`; returns the steps taken.
template <class Done>
long run_until(Simulation& sim, long max_steps, Done done) {
  for (long k = 0; k < max_steps; ++k) {
    sim.step(false);
    if (done(sim)) return k + 1;
  }
  return max_steps;
}

}  // namespace vdwgran::test
