// Speed against error (issues 5, 16): for each vdW law and time step, the samples from which
// bench/speed_vs_error.py estimates the error against a dt = 1e-7 s reference:
// (a) the restitution of a pair and of a wall collision at K contact-onset phases (the start
//     moved back by k/K of one step's travel, k = 0 .. K-1), since where within a step the
//     contact begins moves a single collision by more than a small dt changes it;
// (b) the energy-balance residual per unit of injected work over a driven run, for S seeds
//     (a chaotic run: one seed is one draw);
// (c) the capture speed of a vdW pair at Kc phases (a bisection each, so fewer);
// with the cost of the balance runs in CPU ns per particle per simulated second (CPU time,
// so that other work on the machine does not count).
// Prints one JSON object per line, raw samples only; the script does the statistics, adds the
// driven-structure ensembles (d) and draws the figure.
//
//   speed_vs_error [--phases K] [--capture-phases Kc] [--seeds S] [--dts 1e-7,1e-6,...]
//                  [--laws shifted,hamaker]
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/error.hpp"
#include "sim/probes.hpp"

namespace {

using vdwgran::ProbeSettings;

struct Options {
  std::vector<double> dts = {1e-7, 5e-7, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5};
  std::vector<std::string> laws = {"shifted", "hamaker"};
  int phases = 32, capture_phases = 8, seeds = 5;
};

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> items;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) items.push_back(item);
  return items;
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--phases")
      o.phases = std::stoi(value);
    else if (flag == "--capture-phases")
      o.capture_phases = std::stoi(value);
    else if (flag == "--seeds")
      o.seeds = std::stoi(value);
    else if (flag == "--dts") {
      o.dts.clear();
      for (const std::string& item : split(value)) o.dts.push_back(std::stod(item));
    } else if (flag == "--laws")
      o.laws = split(value);
    else
      throw std::invalid_argument("unknown option " + flag);
  }
  if (o.phases < 1 || o.capture_phases < 1 || o.seeds < 1 || o.dts.empty() || o.laws.empty())
    throw std::invalid_argument(
        "--phases, --capture-phases and --seeds must be >= 1, --dts and --laws not empty");
  return o;
}

// Phases (k + 1/2) / K: evenly spread over one step, none at the step's edge.
double phase(int k, int count) { return (k + 0.5) / count; }

template <class Probe>
nlohmann::json over_phases(int count, Probe probe) {
  nlohmann::json samples = nlohmann::json::array();
  for (int k = 0; k < count; ++k) {
    const double value = probe(phase(k, count));
    samples.push_back(std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr));
  }
  return samples;
}

// The capture speed at each phase; after the first, the bisection starts from +-10% of it
// (falling back to the full bracket where the speed left it), which saves a third of the cost.
nlohmann::json capture_speeds(const ProbeSettings& p, int count) {
  double first = NAN;
  return over_phases(count, [&](double ph) {
    double v = std::isfinite(first)
                   ? vdwgran::measured_capture_speed(p, 1e-3, ph, 0.9 * first, 1.1 * first)
                   : NAN;
    if (!std::isfinite(v)) v = vdwgran::measured_capture_speed(p, 1e-3, ph);
    if (!std::isfinite(first)) first = v;
    return v;
  });
}

nlohmann::json row(const std::string& law, double dt, const Options& o) {
  ProbeSettings p;
  p.dt = dt;
  p.vdw_model = law;
  constexpr double v = 0.01, balance_seconds = 0.02;  // m/s, s
  nlohmann::json balance = nlohmann::json::array();
  double seconds = 0;
  for (int seed = 1; seed <= o.seeds; ++seed) {
    const std::clock_t t0 = std::clock();
    const double e = vdwgran::energy_balance_error(p, balance_seconds, seed);
    seconds += double(std::clock() - t0) / CLOCKS_PER_SEC;
    balance.push_back(std::isfinite(e) ? nlohmann::json(e) : nlohmann::json(nullptr));
  }
  return {
      {"law", law},
      {"dt", dt},
      {"pair_restitution",
       over_phases(o.phases,
                   [&](double ph) { return vdwgran::measured_pair_restitution(v, p, ph); })},
      {"wall_restitution",
       over_phases(o.phases,
                   [&](double ph) { return vdwgran::measured_wall_restitution(v, p, ph); })},
      {"capture_speed", capture_speeds(p, o.capture_phases)},
      {"balance_error", balance},
      {"ns_per_particle_per_simulated_second", 1e9 * seconds / (o.seeds * balance_seconds * 382)}};
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse_options(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "speed_vs_error: %s\n", e.what());
    return 2;
  }
  omp_set_num_threads(1);
  for (const std::string& law : o.laws) {
    for (double dt : o.dts) {
      try {
        std::printf("%s\n", row(law, dt, o).dump().c_str());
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
