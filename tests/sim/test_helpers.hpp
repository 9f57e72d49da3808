// Small scenes for the physics tests, built through the scene parser.
#pragma once
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/simulation.hpp"

namespace vdwgran::test {

// A scene from TOML text plus --set style overrides.
inline Scene scene(const std::string& toml, const std::vector<std::string>& overrides = {}) {
  return parse_scene_text(toml, "<test>", overrides);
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
