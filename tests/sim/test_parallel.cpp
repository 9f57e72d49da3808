// parallel_for: every index once, on at most the threads asked for, the calling thread's share
// on it, a late worker's items taken by the others, from several calling threads, and an
// exception on the calling thread's share comes back after the workers are done.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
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
      for (std::size_t k = 0; k < count; ++k)
        ASSERT_EQ(visits[k].load(), 1) << "k = " << k << ", " << threads << " threads";
      // At most as many threads as asked for (and one per index; fewer where a worker came
      // late and the others took its items), the calling thread's share on it.
      std::set<std::thread::id> ids(by.begin(), by.end());
      EXPECT_LE(ids.size(), std::min<std::size_t>(count, std::size_t(threads)))
          << count << " on " << threads;
      for (std::size_t k = 0; k < count / std::size_t(threads); ++k)
        EXPECT_EQ(by[k], std::this_thread::get_id())
            << "k = " << k << ", the calling thread's share";
    }
  }
  omp_set_num_threads(2);
}

TEST(Parallel, IndexZeroOnTheCallingThreadWhenCountEqualsThreads) {
  omp_set_num_threads(3);
  for (int rep = 0; rep < 100; ++rep) {
    std::vector<std::thread::id> now(3);
    parallel_for(3, true, [&](std::size_t k) { now[k] = std::this_thread::get_id(); });
    EXPECT_EQ(now[0], std::this_thread::get_id()) << "index 0 runs on the calling thread";
  }
  omp_set_num_threads(2);
}

// A worker held up in its items (here: 20 ms each; on a busy machine, its core taken by
// another process) does not hold the loop up: the calling thread, done with its own share,
// takes the items the worker has not claimed.
TEST(Parallel, ALateWorkersItemsAreTakenByTheCaller) {
  omp_set_num_threads(2);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> by(8);
  parallel_for(8, true, [&](std::size_t k) {
    by[k] = std::this_thread::get_id();
    if (by[k] != caller) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  });
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(by[k], caller) << "k = " << k;
  EXPECT_GT(std::count(by.begin() + 4, by.end(), caller), 0)
      << "the worker's share, partly taken by the caller";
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
