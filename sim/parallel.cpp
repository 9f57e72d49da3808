#include "sim/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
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

// The workers of one calling thread. A loop is written, its gate opened and published by
// bumping `epoch_` (release / acquire); each thread takes its share of the items, then the
// items the others have not claimed (take_items), and counts each item in `done_`; the caller
// returns when all are done. Between loops a worker spins for up to kSpin (pausing, then
// yielding), then sleeps on the condition variable; it never spins when the team has more
// threads than the process has cores (a spinning thread would take a core from one that works).
class Team {
 public:
  explicit Team(std::size_t threads) : threads_(threads), cursors_(new Cursor[threads]) {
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
    // The last loop's stragglers gone (workers that looked in after it closed), the loop is
    // written and opened.
    while (entered_.load(std::memory_order_seq_cst) != 0) std::this_thread::yield();
    count_ = count, task_ = task, body_ = body;
    for (std::size_t t = 0; t < threads_; ++t)
      cursors_[t].next.store(count * t / threads_, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
    const std::uint64_t tag = epoch_.load(std::memory_order_relaxed) + 1;  // what publish makes it
    gate_.store(tag << 1 | 1, std::memory_order_seq_cst);
    publish();
    std::exception_ptr failed;
    take_items(0, &failed);
    // All items done (by whichever thread claimed them), the loop closes. Spinning only for
    // kPause: a worker still at work may be waiting for this very core (the scheduler wakes a
    // sleeping thread next to its waker; on a busy machine a core is shared), which a spin
    // would hold for a whole time slice; then yielding.
    const auto spin_until = std::chrono::steady_clock::now() + kPause;
    bool spinning = spin_;
    for (int k = 1; done_.load(std::memory_order_acquire) != count; ++k)
      if (!spinning)
        std::this_thread::yield();
      else if (pause(), k % 64 == 0)
        spinning = std::chrono::steady_clock::now() < spin_until;
    gate_.store(tag << 1, std::memory_order_seq_cst);
    if (failed) std::rethrow_exception(failed);
  }

 private:
  static constexpr std::chrono::microseconds kSpin{200};
  static constexpr std::chrono::microseconds kPause{20};  // of pause instructions, then yields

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
      if (now == seen && spin_) {  // pauses for kPause, then yields (see run), until kSpin
        const auto start = std::chrono::steady_clock::now();
        bool yielding = false;
        for (int k = 1; now == seen; ++k) {
          yielding ? std::this_thread::yield() : pause();
          now = epoch_.load(std::memory_order_acquire);
          if (yielding || k % 64 == 0) {
            const auto waited = std::chrono::steady_clock::now() - start;
            if (waited > kSpin) break;
            yielding = waited > kPause;
          }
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
      // In through the gate, if the loop of this epoch is still open (a worker that comes late,
      // after the caller took all its items, finds it closed and waits for the next).
      entered_.fetch_add(1, std::memory_order_seq_cst);
      if (gate_.load(std::memory_order_seq_cst) == (now << 1 | 1)) take_items(t, nullptr);
      entered_.fetch_sub(1, std::memory_order_seq_cst);
    }
  }

  // Thread t's items of the open loop, k in [count t / threads, count (t + 1) / threads) in
  // order, a grain at a time, then the items that the workers (never the caller: its items
  // are its own, and an exception in one comes back to it) have not claimed yet: a worker
  // held up (its core taken by another process, or asleep) leaves its items to the others,
  // which changes the speed only (results never depend on the thread that runs an item). An
  // exception on the caller (`failed`) is kept, its later items counted done without running
  // and no others taken; one on a worker ends the program (as in an OpenMP region).
  void take_items(std::size_t t, std::exception_ptr* failed) {
    const std::size_t count = count_, grain = std::max<std::size_t>(1, count / (16 * threads_));
    for (std::size_t r = 0; r < threads_; ++r) {
      const std::size_t owner = (t + r) % threads_, end = count * (owner + 1) / threads_;
      if (r > 0 && (owner == 0 || (failed && *failed))) continue;
      std::atomic<std::size_t>& next = cursors_[owner].next;
      for (std::size_t k = next.load(std::memory_order_relaxed); k < end;) {
        const std::size_t upto = std::min(end, k + grain);
        if (!next.compare_exchange_weak(k, upto, std::memory_order_acq_rel)) continue;
        if (!failed) {
          task_(body_, k, upto);
        } else if (!*failed) {
          try {
            task_(body_, k, upto);
          } catch (...) {
            *failed = std::current_exception();
          }
        }
        done_.fetch_add(upto - k, std::memory_order_release);
        k = next.load(std::memory_order_relaxed);
      }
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
  // The items of the loop done; the loop's tag (its epoch) and whether it is open; the
  // workers between the gate and their way out; per thread, its next item.
  alignas(64) std::atomic<std::size_t> done_{0};
  alignas(64) std::atomic<std::uint64_t> gate_{0};
  alignas(64) std::atomic<std::size_t> entered_{0};
  struct alignas(64) Cursor {
    std::atomic<std::size_t> next{0};
  };
  std::unique_ptr<Cursor[]> cursors_;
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
