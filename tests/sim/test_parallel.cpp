// parallel_for: every index once, on the threads asked for, from several calling threads, and
// an exception on the calling thread's share comes back after the workers are done.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "sim/parallel.hpp"

namespace vdwgran {
namespace {

TEST(Parallel, EveryIndexOnceForAnyCountAndThreadCount) {
  for (int threads : {1, 2, 3, 5, 8}) {
    omp_set_num_threads(threads);
    for (std::size_t count : {0, 1, 2, 3, 7, 8, 64, 1000}) {
      std::vector<std::atomic<int>> visits(count);
      std::vector<std::thread::id> by(count);
      parallel_for(count, true, [&](std::size_t k) {
        visits[k].fetch_add(1);
        by[k] = std::this_thread::get_id();
      });
      for (std::size_t k = 0; k < count; ++k) ASSERT_EQ(visits[k].load(), 1) << "k = " << k << ", " << threads << " threads";
      // As many threads as asked for (at most one per index), in contiguous ranges.
      std::set<std::thread::id> ids(by.begin(), by.end());
      EXPECT_EQ(ids.size(), std::min<std::size_t>(count, std::size_t(threads))) << count << " on " << threads;
      std::size_t changes = 0;
      for (std::size_t k = 1; k < count; ++k) changes += by[k] != by[k - 1];
      if (count > 0) {
        EXPECT_EQ(changes + 1, ids.size()) << "each thread's indices are contiguous";
      }
    }
  }
  omp_set_num_threads(2);
}

TEST(Parallel, IndexEqualsThreadWhenCountEqualsThreads) {
  omp_set_num_threads(3);
  std::vector<std::thread::id> by(3);
  for (int rep = 0; rep < 100; ++rep) {
    std::vector<std::thread::id> now(3);
    parallel_for(3, true, [&](std::size_t k) { now[k] = std::this_thread::get_id(); });
    EXPECT_EQ(now[0], std::this_thread::get_id()) << "index 0 runs on the calling thread";
    if (rep > 0) {
      EXPECT_EQ(now, by) << "the same thread for the same index, loop after loop";
    }
    by = now;
  }
  omp_set_num_threads(2);
}

TEST(Parallel, NotParallelRunsInline) {
  omp_set_num_threads(4);
  std::vector<std::thread::id> by(100);
  parallel_for(100, false, [&](std::size_t k) { by[k] = std::this_thread::get_id(); });
  for (const auto& id : by) EXPECT_EQ(id, std::this_thread::get_id());
  omp_set_num_threads(2);
}

TEST(Parallel, TwoCallingThreadsHaveTeamsOfTheirOwn) {
  std::atomic<long> total{0};
  auto caller = [&] {
    omp_set_num_threads(2);
    for (int rep = 0; rep < 2000; ++rep)
      parallel_for(10, true, [&](std::size_t k) { total.fetch_add(long(k)); });
  };
  std::thread a(caller), b(caller);
  a.join(), b.join();
  EXPECT_EQ(total.load(), 2L * 2000 * 45);
}

TEST(Parallel, ExceptionOnTheCallingThreadComesBackAfterTheWorkers) {
  omp_set_num_threads(2);
  std::atomic<int> done{0};
  EXPECT_THROW(parallel_for(2, true,
                            [&](std::size_t k) {
                              if (k == 0) throw std::runtime_error("share 0");
                              std::this_thread::sleep_for(std::chrono::milliseconds(20));
                              done.fetch_add(1);
                            }),
               std::runtime_error);
  EXPECT_EQ(done.load(), 1) << "the worker's share finished before the exception came back";
  // The team still works.
  std::atomic<int> after{0};
  parallel_for(2, true, [&](std::size_t) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 2);
}

}  // namespace
}  // namespace vdwgran
