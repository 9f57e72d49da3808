// Which thread runs which blocks of slots in a force evaluation, and how the threads hand
// blocks to one another (see BlockSchedule::run).
#pragma once
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/neighbour.hpp"
#include "sim/parallel.hpp"
#include "sim/state.hpp"

namespace vdwgran {

// Adds the seconds since the last call to one of the step's timers.
class PhaseClock {
 public:
  void lap(double& into) {
    auto now = std::chrono::steady_clock::now();
    into += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// The seconds of one BlockSchedule::run: its wall time, the threads' seconds in each pass
// (summed over threads), the busiest thread's seconds and the threads' mean.
struct PassTimes {
  double wall = 0, pairs = 0, particles = 0, busiest = 0, mean = 0;
};

// Where block b sits in its thread's run of blocks: `first` (else the thread did block b - 1's
// pairs just before, its data still in cache), `last` (no block follows on the thread).
struct RunPlace {
  bool first, last;
};

class BlockSchedule {
 public:
  // pairs(b, place) and then particles(b) for every block b of the slots of the n particles in
  // `list`, fused block by block while the block's data are in cache, on threads_available()
  // threads when `parallel`. particles(b) needs the forces of every block that owns an entry
  // naming b's particles (list.needed_blocks): for most blocks the block itself and ones done
  // just before on the same thread. Each thread takes a run of consecutive blocks; the blocks
  // whose needed pairs lie in another run wait: the first few of each run (named by the run
  // before) and the last few of the last run (named across the periodic ends of x by the
  // first run). A waiting block is taken after its own run by the thread whose pairs it needs
  // last, when those are done, as they almost always are by then; the rest wait for all
  // pairs (as do those of a run that another thread took over: parallel_for gives a late
  // thread's run to one done with its own). `new_list`: the list was rebuilt since the last
  // run (the plan is made again).
  //
  // `place` (RunPlace) lets the pair pass carry a tail of block b - 1's work along block b's
  // (the pair losses: LossChain in pair_kernel.hpp), ending it at a run's last block.
  //
  // pairs(b, place) and particles(b) must write only block b's data, and pairs(b, place) also
  // that of block b - 1's carried work (unless place.first): then which thread runs a block
  // changes the speed only, never the bits.
  template <class Pairs, class Particles>
  PassTimes run(const NeighbourList& list, std::size_t n, bool parallel, bool new_list,
                Pairs&& pairs, Particles&& particles);

 private:
  void plan(const NeighbourList& list, std::size_t n, std::size_t runs);

  // Per block, for the hand-off between threads: the run whose pairs are done (its stamp),
  // and whether a waiting block was taken by its taker. A cache line each: threads write
  // neighbouring blocks every step, and a line shared by two cores moves between them on
  // every write.
  struct alignas(64) Hand {
    long pairs_done = 0;
    std::uint8_t taken = 0;
  };
  // Per run (a line each): its thread's seconds in each pass at the last run, the run's
  // estimated cost, and its seconds in both passes since it was planned.
  struct alignas(64) RunTimes {
    double pairs = 0, particles = 0;
    double cost = 0, busy = 0;
  };

  // The plan, written before the threads start and only read by them: the runs' first blocks
  // (and the block count last), whether each block waits, and per run the waiting blocks its
  // thread takes after its own.
  std::vector<std::size_t> first_;
  std::vector<std::uint8_t> waiting_;
  std::vector<std::vector<std::uint32_t>> takes_;
  std::vector<Hand> hands_;
  std::vector<RunTimes> run_times_;
  // Per run, its thread's measured seconds per unit of estimated cost, relative to the mean
  // (1 where the threads are alike): the plan gives a slower thread less. One set per thread
  // count (paces_[runs]).
  std::vector<std::vector<double>> paces_;
  long stamp_ = 0;  // runs so far
};

template <class Pairs, class Particles>
PassTimes BlockSchedule::run(const NeighbourList& list, std::size_t n, bool parallel, bool new_list,
                             Pairs&& pairs, Particles&& particles) {
  const std::size_t nblocks = (n + kSumBlock - 1) / kSumBlock;
  const std::size_t runs = parallel ? std::min(nblocks, threads_available()) : 1;
  if (new_list || first_.size() != runs + 1) plan(list, n, runs);
  const long stamp = ++stamp_;
  PhaseClock clock;
  parallel_for(runs, parallel, [&](std::size_t c) {
    PhaseClock block_clock;
    double pair_time = 0, particle_time = 0;
    for (std::size_t b = first_[c]; b < first_[c + 1]; ++b) {
      pairs(b, RunPlace{b == first_[c], b + 1 == first_[c + 1]});
      __atomic_store_n(&hands_[b].pairs_done, stamp,
                       __ATOMIC_RELEASE);  // its entries' forces, for others
      block_clock.lap(pair_time);
      if (!waiting_[b]) particles(b);
      block_clock.lap(particle_time);
    }
    for (const std::uint32_t b : takes_[c]) {
      bool ready = true;
      for (const std::uint32_t* d = list.needed_blocks_begin(b);
           d != list.needed_blocks_end(b) && ready; ++d)
        ready = __atomic_load_n(&hands_[*d].pairs_done, __ATOMIC_ACQUIRE) == stamp;
      hands_[b].taken = ready;
      if (ready) particles(b);
    }
    block_clock.lap(particle_time);
    run_times_[c].pairs = pair_time, run_times_[c].particles = particle_time;
    run_times_[c].busy += pair_time + particle_time;
  });
  bool left = false;
  for (const auto& taken : takes_)
    for (const std::uint32_t b : taken) left |= !hands_[b].taken;
  if (left)
    parallel_for(nblocks, parallel, [&](std::size_t b) {
      if (waiting_[b] && !hands_[b].taken) particles(b);
    });
  PassTimes t;
  for (std::size_t c = 0; c < runs; ++c) {
    t.pairs += run_times_[c].pairs, t.particles += run_times_[c].particles;
    t.busiest = std::max(t.busiest, run_times_[c].pairs + run_times_[c].particles);
  }
  t.mean = (t.pairs + t.particles) / double(runs);
  clock.lap(t.wall);
  return t;
}

}  // namespace vdwgran
