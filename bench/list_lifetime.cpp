// Issue 20, direction (a): how long a neighbour list stays exactly valid (every pair within
// reach at the current positions listed) against the half-skin trigger, on the coexistence
// bench state: a shadow copy of the list (pairs by particle id) made at a rebuild is checked at
// every later step, for the particles that moved more than half the skin since it (only their
// pairs can have come within reach unlisted), until an unlisted pair is within reach.
//   build/bench/list_lifetime [steps = 3000]
// prints the rebuilds of the run and the shadow lists' lifetimes (steps, and in brackets the
// particles past half the skin at the end): what a trigger exact per particle would allow.
// A different trigger changes the steps at which the storage is re-ordered, so the bits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>
#include <vector>

#include "bench/scenes.hpp"
#include "sim/simulation.hpp"
using namespace vdwgran;
int main(int argc, char** argv) {
  Scene sc = bench::coexistence();
  Simulation sim(sc);
  const double d = sim.derived().diameter, reach = sim.derived().reach, skin = sc.skin_d * d;
  const double lx = sim.derived().box[0], ly = sim.derived().box[1];
  std::unordered_set<std::uint64_t> shadow;  // pairs by id
  bool tracking = false;
  long born = 0;
  long last_builds = sim.neighbours().builds();
  std::vector<long> lifetimes, fastcount;
  long steps = argc > 1 ? atol(argv[1]) : 3000;
  std::vector<double> rx, ry, rz;  // shadow reference by id
  long max_fast = 0;
  for (long t = 0; t < steps; ++t) {
    sim.step(false);
    const State& s = sim.state();
    const NeighbourList& L = sim.neighbours();
    const std::size_t n = s.size();
    if (!tracking && L.builds() != last_builds) {
      shadow.clear();
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t e = L.first(i); e < L.first(i + 1); ++e) {
          std::uint64_t a = s.id[i], b = s.id[L.partner(e)];
          if (a > b) std::swap(a, b);
          shadow.insert(a << 32 | b);
        }
      rx.assign(n, 0);
      ry.assign(n, 0);
      rz.assign(n, 0);
      for (std::size_t i = 0; i < n; ++i)
        rx[s.id[i]] = s.x[i], ry[s.id[i]] = s.y[i], rz[s.id[i]] = s.z[i];
      tracking = true;
      born = t;
      max_fast = 0;
    }
    last_builds = L.builds();
    if (tracking) {
      // fast set: moved > skin/2 since shadow reference
      std::vector<std::size_t> fast;
      for (std::size_t i = 0; i < n; ++i) {
        double dx = s.x[i] - rx[s.id[i]], dy = s.y[i] - ry[s.id[i]], dz = s.z[i] - rz[s.id[i]];
        if (dx * dx + dy * dy + dz * dz > 0.25 * skin * skin) fast.push_back(i);
      }
      max_fast = std::max<long>(max_fast, fast.size());
      bool valid = true;
      for (std::size_t j : fast) {
        for (std::size_t i = 0; i < n && valid; ++i) {
          if (i == j) continue;
          double dx = PeriodicBox::wrap_delta(s.x[i] - s.x[j], lx),
                 dy = PeriodicBox::wrap_delta(s.y[i] - s.y[j], ly), dz = s.z[i] - s.z[j];
          if (dx * dx + dy * dy + dz * dz < reach * reach) {
            std::uint64_t a = s.id[i], b = s.id[j];
            if (a > b) std::swap(a, b);
            if (!shadow.count(a << 32 | b)) valid = false;
          }
        }
        if (!valid) break;
      }
      if (!valid) {
        lifetimes.push_back(t - born);
        fastcount.push_back(max_fast);
        tracking = false;
      }
    }
  }
  double mean = 0;
  for (long l : lifetimes) mean += l;
  mean /= std::max<size_t>(1, lifetimes.size());
  std::printf(
      "steps %ld builds %ld (%.1f per 1000), exact-valid lifetimes: %zu, mean %.1f steps ->%.1f "
      "per 1000\n",
      steps, sim.neighbours().builds(), 1000.0 * sim.neighbours().builds() / steps,
      lifetimes.size(), mean, 1000.0 / mean);
  for (size_t k = 0; k < lifetimes.size() && k < 30; ++k)
    std::printf("%ld(%ld) ", lifetimes[k], fastcount[k]);
  std::printf("\n");
}
