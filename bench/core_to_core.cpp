// Issue 20: the round trip of one cache line between two cores (bench/LAYOUT.md, "Why two
// threads gain only 1.3x in the coexistence state"). Two threads, pinned to the first two
// cores this process may use, hand a counter back and forth through one cache line; the
// time per hand-off pair is what every line written by one thread and then read by the other
// costs in latency. `build/bench/core_to_core [round trips=2000000]`: medians of 5 rounds.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

// The n-th core (n = 0, 1) of this process's affinity mask, or -1.
int usable_core(int n) {
  cpu_set_t mask;
  if (sched_getaffinity(0, sizeof(mask), &mask) != 0) return -1;
  for (int c = 0, seen = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mask) && seen++ == n) return c;
  return -1;
}

void pin_to(int core) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(core, &one);
  pthread_setaffinity_np(pthread_self(), sizeof(one), &one);
}

// ns per round trip over `trips` round trips between cores a and b.
double round_trip_ns(int a, int b, long trips) {
  alignas(64) static std::atomic<long> line{0};
  line.store(0);
  std::thread other([&] {
    pin_to(b);
    for (long i = 0; i < trips; ++i) {
      while (line.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      line.store(2 * i + 2, std::memory_order_release);
    }
  });
  pin_to(a);
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < trips; ++i) {
    line.store(2 * i + 1, std::memory_order_release);
    while (line.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  other.join();
  return ns / double(trips);
}

}  // namespace

int main(int argc, char** argv) {
  const long trips = argc > 1 ? std::atol(argv[1]) : 2000000;
  const int a = usable_core(0), b = usable_core(1);
  if (trips <= 0 || a < 0 || b < 0) {
    std::fprintf(stderr,
                 "core_to_core: needs two usable cores and a positive count of round "
                 "trips (got %s)\n",
                 argc > 1 ? argv[1] : "the default");
    return 2;
  }
  std::vector<double> ns;
  for (int round = 0; round < 5; ++round) ns.push_back(round_trip_ns(a, b, trips));
  std::sort(ns.begin(), ns.end());
  std::printf(
      "cores %d and %d: one cache line's round trip %.0f ns (median of 5 rounds of %ld; "
      "%.0f-%.0f)\n",
      a, b, ns[2], trips, ns.front(), ns.back());
  return 0;
}
