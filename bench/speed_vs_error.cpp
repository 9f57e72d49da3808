// Speed against error (issue 5): for each vdW law and time step, the error against a
// dt = 1e-7 s reference of (a) the restitution of a pair and of a wall collision, (b) the
// energy-balance residual per unit of injected work over a driven run, (c) the capture speed
// of a vdW pair, with the cost of the driven run in ns per particle per simulated second.
// Prints one JSON object per line; bench/speed_vs_error.py adds (d) and draws the figure.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/error.hpp"
#include "sim/probes.hpp"

int main(int argc, char** argv) {
  using vdwgran::ProbeSettings;
  omp_set_num_threads(1);
  std::vector<double> dts = {1e-7, 5e-7, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5};
  if (argc > 1 && std::string(argv[1]) == "--quick") dts = {1e-7, 1e-6, 1e-5};
  for (const char* law : {"shifted", "hamaker"}) {
    for (double dt : dts) {
      ProbeSettings p;
      p.dt = dt;
      p.vdw_model = law;
      try {
        auto t0 = std::chrono::steady_clock::now();
        const double balance = vdwgran::energy_balance_error(p, 0.02);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        nlohmann::json row = {
            {"law", law},
            {"dt", dt},
            {"pair_restitution", vdwgran::measured_pair_restitution(0.01, p)},
            {"wall_restitution", vdwgran::measured_wall_restitution(0.01, p)},
            {"balance_error", balance},
            {"capture_speed", vdwgran::measured_capture_speed(p, 1e-3)},
            {"ns_per_particle_per_simulated_second", 1e9 * seconds / (0.02 * 382)}};
        for (auto& [k, v] : row.items())
          if (v.is_number_float() && !std::isfinite(v.get<double>())) v = nullptr;
        std::printf("%s\n", row.dump().c_str());
      } catch (const vdwgran::InputError& e) {  // a dt the scene validation refuses
        std::printf(
            "%s\n",
            nlohmann::json({{"law", law}, {"dt", dt}, {"refused", e.what()}}).dump().c_str());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
