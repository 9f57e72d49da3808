#include "sim/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "sim/error.hpp"
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#if defined(__linux__)
#include <sched.h>
#endif

namespace vdwgran::detail {
namespace {

// The cores this process may run on: its affinity mask where there is one (Slurm's -c, a
// cgroup's cpuset, taskset), else the machine's.
std::size_t usable_cores() {
#if defined(__linux__)
  cpu_set_t mask;
  if (sched_getaffinity(0, sizeof(mask), &mask) == 0)
    return std::size_t(std::max(1, CPU_COUNT(&mask)));
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

void pause() {
#if defined(__x86_64__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// The workers of one calling thread. A loop is published by bumping `epoch_` (the loop's
// fields are written before, read after: release / acquire); each worker runs its share and
// counts itself in `finished_`. Between loops a worker spins for up to kSpin, then sleeps on
// the condition variable; it never spins when the team has more threads than the process has
// cores (a spinning thread would take a core from one that works).
class Team {
 public:
  explicit Team(std::size_t threads) : threads_(threads) {
    spin_ = threads <= usable_cores();
    try {
      for (std::size_t t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
    } catch (const std::system_error& e) {  // no memory for a stack, a process limit
      const std::size_t started = workers_.size() + 1;
      stop_workers();
      throw InputError("cannot start " + std::to_string(threads) + " threads (" +
                       std::to_string(started) + " started: " + e.what() +
                       "); use fewer with --threads or OMP_NUM_THREADS");
    }
  }
  ~Team() { stop_workers(); }
  std::size_t threads() const { return threads_; }

  void run(std::size_t count, Task task, void* body) {
    count_ = count, task_ = task, body_ = body;
    finished_.store(0, std::memory_order_relaxed);
    publish();
    std::exception_ptr failed;
    try {
      task(body, 0, count / threads_);
    } catch (...) {
      failed = std::current_exception();
    }
    while (finished_.load(std::memory_order_acquire) != threads_ - 1)
      if (spin_)
        pause();
      else
        std::this_thread::yield();
    if (failed) std::rethrow_exception(failed);
  }

 private:
  static constexpr std::chrono::microseconds kSpin{200};

  void stop_workers() {
    stop_ = true;
    publish();
    for (std::thread& w : workers_) w.join();
    workers_.clear();
  }

  void publish() {
    epoch_.fetch_add(1, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_all();
    }
  }

  void work(std::size_t t) {
    std::uint64_t seen = 0;
    for (;;) {
      std::uint64_t now = epoch_.load(std::memory_order_acquire);
      if (now == seen && spin_) {
        const auto until = std::chrono::steady_clock::now() + kSpin;
        for (int k = 1; now == seen; ++k) {
          pause();
          now = epoch_.load(std::memory_order_acquire);
          if (k % 256 == 0 && std::chrono::steady_clock::now() > until) break;
        }
      }
      if (now == seen) {
        std::unique_lock<std::mutex> lock(mutex_);
        sleepers_.fetch_add(1, std::memory_order_seq_cst);
        wake_.wait(lock, [&] { return (now = epoch_.load(std::memory_order_seq_cst)) != seen; });
        sleepers_.fetch_sub(1, std::memory_order_relaxed);
      }
      seen = now;
      if (stop_) return;
      task_(body_, count_ * t / threads_, count_ * (t + 1) / threads_);
      finished_.fetch_add(1, std::memory_order_release);
    }
  }

  const std::size_t threads_;
  bool spin_ = true;
  std::vector<std::thread> workers_;
  // The loop being run.
  std::size_t count_ = 0;
  Task task_ = nullptr;
  void* body_ = nullptr;
  std::atomic<bool> stop_{false};
  alignas(64) std::atomic<std::uint64_t> epoch_{0};
  alignas(64) std::atomic<std::size_t> finished_{0};
  alignas(64) std::atomic<int> sleepers_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace

void run_on_team(std::size_t count, std::size_t threads, Task task, void* body) {
  thread_local std::unique_ptr<Team> team;
  if (!team || team->threads() != threads) {
    team.reset();
    team = std::make_unique<Team>(threads);
  }
  team->run(count, task, body);
}

}  // namespace vdwgran::detail
