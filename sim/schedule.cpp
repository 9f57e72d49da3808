#include "sim/schedule.hpp"

namespace vdwgran {

// The runs of `runs` threads, which of their blocks wait, and which thread takes each waiting
// block. Each thread takes a run of blocks of about equal estimated cost (7 units per listed
// pair, 6 per particle: the two passes' costs on the bench scenes) rather than of equal count
// (a plug, or the denser gas at the bottom wall, puts more pairs in some blocks), counting the
// particles of a run's first, waiting, blocks to the thread before. A waiting block is taken
// by the thread whose pairs it needs last. The shares follow the threads' measured pace: on a
// shared machine one core can run much slower than the other for minutes, and the boundary
// blocks cost more than the estimate (their data cross between the cores); each plan moves
// half the way to the split that would have balanced the runs measured since the last.
void BlockSchedule::plan(const NeighbourList& list, std::size_t n, std::size_t runs) {
  const std::size_t nblocks = (n + kSumBlock - 1) / kSumBlock;
  hands_.resize(nblocks);
  if (paces_.size() <= runs) paces_.resize(runs + 1);
  std::vector<double>& pace = paces_[runs];  // kept when the thread count changes and back
  if (pace.size() != runs) pace.assign(runs, 1.0);
  if (run_times_.size() != runs) run_times_.assign(runs, RunTimes{});
  bool measured = runs > 1;
  for (const RunTimes& r : run_times_) measured &= r.busy > 0 && r.cost > 0;
  if (measured) {
    double mean = 0;
    for (const RunTimes& r : run_times_) mean += r.busy / r.cost / double(runs);
    for (std::size_t c = 0; c < runs; ++c)  // within [0.5, 2]: no run is left empty
      pace[c] = std::clamp(0.5 * pace[c] + 0.5 * run_times_[c].busy / run_times_[c].cost / mean,
                           0.5, 2.0);
  }
  double inverse_pace = 0;
  for (const double p : pace) inverse_pace += 1.0 / p;
  first_.resize(runs + 1);
  const auto cost_below = [&](std::size_t b) {  // of blocks [0, b)
    const std::size_t end = std::min(n, b * kSumBlock);
    return 7.0 * double(list.first(end)) + 6.0 * double(end);
  };
  const auto waits = [&](std::size_t b, std::size_t run_first) {
    return list.first_owner_block(b) < run_first;
  };
  for (int round = 0; round < 2; ++round) {  // the second with the waiting blocks counted before
    std::size_t b = 0;
    double before = 0;  // the share of the runs before c
    for (std::size_t c = 0; c <= runs; ++c) {
      double share = cost_below(nblocks) * before;
      if (c < runs) before += 1.0 / pace[c] / inverse_pace;
      if (round == 1 && c > 0 && c < runs)
        for (std::size_t w = first_[c]; w < first_[c + 1] && waits(w, first_[c]); ++w)
          share -= 6.0 * double(std::min(n, (w + 1) * kSumBlock) - w * kSumBlock);
      while (b < nblocks && cost_below(b) < share) ++b;
      first_[c] = c == runs ? nblocks : std::max(b, c > 0 ? first_[c - 1] : 0);
    }
  }
  waiting_.assign(nblocks, 0);
  takes_.resize(runs);
  for (auto& taken : takes_) taken.clear();
  for (std::size_t c = 0; c < runs; ++c)
    for (std::size_t b = first_[c]; b < first_[c + 1]; ++b) {
      if (!waits(b, first_[c])) continue;
      waiting_[b] = 1;
      // The run whose needed pairs come last: the largest share of its run done by then.
      std::size_t taker = c, r = 0;
      double latest = -1;
      for (const std::uint32_t* d = list.needed_blocks_begin(b); d != list.needed_blocks_end(b);
           ++d) {
        while (*d >= first_[r + 1]) ++r;
        const double done = double(*d + 1 - first_[r]) / double(first_[r + 1] - first_[r]);
        if (done > latest) latest = done, taker = r;
      }
      takes_[taker].push_back(std::uint32_t(b));
    }
  for (std::size_t c = 0; c < runs; ++c) {
    run_times_[c].cost = cost_below(first_[c + 1]) - cost_below(first_[c]);
    run_times_[c].busy = 0;
  }
}

}  // namespace vdwgran
