// The one way sim/ runs loops on threads.
#pragma once
#include <omp.h>

#include <cstddef>
#include <memory>
#include <type_traits>

namespace vdwgran {

// Below this many particles the loops run inline on the calling thread: a parallel region
// costs microseconds, more than a small system's whole step. Threads never change results.
inline constexpr std::size_t kParallelMin = 1024;

// The threads a parallel_for may use: OpenMP's setting (OMP_NUM_THREADS, omp_set_num_threads,
// `vdwgran run --threads`).
inline std::size_t threads_available() { return std::size_t(omp_get_max_threads()); }

namespace detail {
using Task = void (*)(void* body, std::size_t begin, std::size_t end);
// Runs task(body, begin, end) over the items [0, count) on at most `threads` threads (the
// caller and threads - 1 workers of its own team). Thread t's share is [count t / threads,
// count (t + 1) / threads), claimed a grain of items at a time, in order; a thread done with
// its share takes the grains of the workers' shares not claimed yet (a worker held up by a
// busy machine does not hold the loop up), never the caller's: the caller's share always runs
// on the caller. Every item runs once; returns when all are done (waiting with pauses for
// 20 us, then yields). An exception on the calling thread is rethrown once all items are done
// (the caller's later items do not run); one on a worker ends the program (as in an OpenMP
// region).
void run_on_team(std::size_t count, std::size_t threads, Task task, void* body);
}  // namespace detail

// body(k) for k in [0, count): split statically over threads_available() threads when
// `parallel` (k = c on thread c when count equals the thread count), except that a worker's
// indices not started when another thread is done with its own are taken by that other
// (run_on_team): which thread runs an index may change from loop to loop, but the calling
// thread always runs the first share (index 0 among them). The workers are a team of the
// calling thread that waits for the next loop spinning (sleeping when nothing comes for a
// while, or when there are more threads than cores): a step runs a few such loops, and a
// dilute gas's step is short enough that the hand-off of an OpenMP parallel region, several
// times that of a spinning team, is a visible part of it (`make bench` shows the 2-thread
// speed-up).
template <class Body>
void parallel_for(std::size_t count, bool parallel, Body&& body) {
  const std::size_t threads = parallel && count > 1 ? threads_available() : 1;
  if (threads <= 1) {
    for (std::size_t k = 0; k < count; ++k) body(k);
    return;
  }
  using B = std::remove_reference_t<Body>;
  detail::run_on_team(
      count, threads,
      [](void* b, std::size_t begin, std::size_t end) {
        B& f = *static_cast<B*>(b);
        for (std::size_t k = begin; k < end; ++k) f(k);
      },
      const_cast<void*>(static_cast<const void*>(std::addressof(body))));
}

}  // namespace vdwgran
