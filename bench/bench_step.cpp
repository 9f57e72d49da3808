// Whole-step cost of the benchmark scenes (issue 5): ns per particle-step, 1 and 2 threads, the
// 2-thread speed-up within one run (BM_Alternating*), and of two 1-thread runs at once
// (BM_TwoRuns*: the machine's own limit on two threads).
//   build/bench/bench_step --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Scenes: the paper box (160 x 20 x 18.5 d) at dt = 1e-6 s with the dilute initial gas at
// phi = 0.10 (N = 11,306) and 0.20 (N = 22,613), and a dense state: an FCC block holding 80%
// of the particles at phi = 0.20 plus gas (built with init.mode = "explicit"), and a real
// coexistence state (bench/coexistence_state.txt: a plug in a hot gas, 40 x 10 x 18.5 d).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "bench/scenes.hpp"
#include "sim/simulation.hpp"

namespace {

using vdwgran::Simulation;

void run_steps(benchmark::State& st, const vdwgran::Scene& scene) {
  omp_set_num_threads(int(st.range(0)));
  Simulation sim(scene);
  for (int k = 0; k < 200; ++k) sim.step(false);  // warm the caches and the list
  const long steps_per_iteration = 200;
  long builds0 = sim.neighbours().builds(), steps = 0;
  const vdwgran::StepTimers t0 = sim.timers();
  for (auto _ : st) {
    for (long k = 0; k < steps_per_iteration; ++k) sim.step(false);
    steps += steps_per_iteration;
  }
  const double particle_steps = double(steps) * double(sim.derived().n_particles);
  st.counters["ns_per_particle_step"] = benchmark::Counter(
      particle_steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["rebuilds_per_1000_steps"] =
      1000.0 * double(sim.neighbours().builds() - builds0) / double(steps);
  st.counters["N"] = double(sim.derived().n_particles);
  const vdwgran::StepTimers& t1 = sim.timers();
  const double pairs = t1.pairs - t0.pairs, particles = t1.particles - t0.particles;
  const double neighbours = t1.neighbours - t0.neighbours,
               integration = t1.integration - t0.integration;
  const double all = pairs + particles + neighbours + integration;
  st.counters["share_pairs"] = pairs / all;
  st.counters["share_particles"] = particles / all;  // incidence sums, wall forces, kicks and drift
  st.counters["share_other"] = integration / all;    // wall positions, books
  st.counters["share_neighbours"] = neighbours / all;
  // The threads' mean busy time in the fused force passes over the busiest one's (1: even).
  st.counters["thread_balance"] =
      (t1.mean_thread - t0.mean_thread) / (t1.busiest_thread - t0.busiest_thread);
  double listed = 0;
  for (std::size_t i = 0; i < sim.state().size(); ++i) listed += sim.neighbours().count(i);
  st.counters["neighbours_per_particle"] = listed / double(sim.state().size());
}

// Two 1-thread runs of the scene at once, on two threads of their own (nothing shared but the
// hardware): what the machine allows two threads. ns_per_particle_step is each run's.
void run_two_at_once(benchmark::State& st, const vdwgran::Scene& scene) {
  std::unique_ptr<Simulation> sims[2];
  auto on_two_threads = [&](auto&& work) {
    std::thread other([&] {
      omp_set_num_threads(1);
      work(1);
    });
    omp_set_num_threads(1);
    work(0);
    other.join();
  };
  on_two_threads([&](int k) {
    sims[k] = std::make_unique<Simulation>(scene);
    for (int s = 0; s < 200; ++s) sims[k]->step(false);
  });
  const long steps_per_iteration = 200;
  long steps = 0;
  double seconds[2] = {0, 0};  // each run's own
  for (auto _ : st) {
    on_two_threads([&](int k) {
      const auto start = std::chrono::steady_clock::now();
      for (long s = 0; s < steps_per_iteration; ++s) sims[k]->step(false);
      seconds[k] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    });
    steps += steps_per_iteration;
  }
  const double particle_steps = double(steps) * double(sims[0]->derived().n_particles);
  st.counters["ns_per_particle_step"] = benchmark::Counter(
      particle_steps * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["N"] = double(sims[0]->derived().n_particles);
  // The slower run's time over the faster's: above 1 when one core of the machine is slower.
  st.counters["core_ratio"] = std::max(seconds[0], seconds[1]) / std::min(seconds[0], seconds[1]);
}

// One run whose thread count alternates, 1 then 2 then 2 then 1 and so on, every 100 timed
// steps (10 untimed steps after each switch: the second thread wakes, the data move back to
// its core): the 2-thread speed-up measured on the same state at the same minute, which the
// drifts of this shared machine (up to 1.5x between minutes) leave alone.
void run_alternating(benchmark::State& st, const vdwgran::Scene& scene) {
  omp_set_num_threads(2);
  Simulation sim(scene);
  for (int k = 0; k < 200; ++k) sim.step(false);
  double seconds[2] = {0, 0};
  long iteration = 0;
  for (auto _ : st) {
    for (int half = 0; half < 2; ++half) {
      const int threads = 1 + ((half + iteration) % 2);
      omp_set_num_threads(threads);
      for (int k = 0; k < 10; ++k) sim.step(false);
      const auto start = std::chrono::steady_clock::now();
      for (int k = 0; k < 100; ++k) sim.step(false);
      seconds[threads - 1] +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    ++iteration;
  }
  st.counters["speedup"] = seconds[0] / seconds[1];
  st.counters["N"] = double(sim.derived().n_particles);
}

void BM_DiluteGas010(benchmark::State& st) { run_steps(st, vdwgran::bench::dilute_gas(0.10)); }
void BM_DiluteGas020(benchmark::State& st) { run_steps(st, vdwgran::bench::dilute_gas(0.20)); }
void BM_DensePlug020(benchmark::State& st) { run_steps(st, vdwgran::bench::dense_plug(0.20)); }
void BM_AmorphousPlug020(benchmark::State& st) {
  run_steps(st, vdwgran::bench::dense_plug(0.20, 0.8, 0.02));
}

void BM_Coexistence020(benchmark::State& st) { run_steps(st, vdwgran::bench::coexistence()); }

void BM_TwoRunsDiluteGas010(benchmark::State& st) {
  run_two_at_once(st, vdwgran::bench::dilute_gas(0.10));
}
void BM_TwoRunsDiluteGas020(benchmark::State& st) {
  run_two_at_once(st, vdwgran::bench::dilute_gas(0.20));
}
void BM_TwoRunsDensePlug020(benchmark::State& st) {
  run_two_at_once(st, vdwgran::bench::dense_plug(0.20));
}
void BM_TwoRunsAmorphousPlug020(benchmark::State& st) {
  run_two_at_once(st, vdwgran::bench::dense_plug(0.20, 0.8, 0.02));
}

void BM_TwoRunsCoexistence020(benchmark::State& st) {
  run_two_at_once(st, vdwgran::bench::coexistence());
}

void BM_AlternatingDiluteGas010(benchmark::State& st) {
  run_alternating(st, vdwgran::bench::dilute_gas(0.10));
}
void BM_AlternatingDiluteGas020(benchmark::State& st) {
  run_alternating(st, vdwgran::bench::dilute_gas(0.20));
}
void BM_AlternatingDensePlug020(benchmark::State& st) {
  run_alternating(st, vdwgran::bench::dense_plug(0.20));
}
void BM_AlternatingAmorphousPlug020(benchmark::State& st) {
  run_alternating(st, vdwgran::bench::dense_plug(0.20, 0.8, 0.02));
}
void BM_AlternatingCoexistence020(benchmark::State& st) {
  run_alternating(st, vdwgran::bench::coexistence());
}

BENCHMARK(BM_DiluteGas010)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_DiluteGas020)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_DensePlug020)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AmorphousPlug020)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_Coexistence020)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AlternatingDiluteGas010)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AlternatingDiluteGas020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AlternatingDensePlug020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AlternatingAmorphousPlug020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_AlternatingCoexistence020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_TwoRunsDiluteGas010)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_TwoRunsDiluteGas020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_TwoRunsDensePlug020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_TwoRunsAmorphousPlug020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_TwoRunsCoexistence020)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
