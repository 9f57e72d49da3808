// The one way sim/ runs loops on threads.
#pragma once
#include <cstddef>

#include <omp.h>

namespace vdwgran {

// Below this many particles the loops run inline on the calling thread: a parallel region
// costs microseconds, more than a small system's whole step. Threads never change results.
inline constexpr std::size_t kParallelMin = 1024;

// The threads a parallel_for may use.
inline std::size_t threads_available() { return std::size_t(omp_get_max_threads()); }

// body(k) for k in [0, count): split statically over the OpenMP threads when `parallel`.
template <class Body>
void parallel_for(std::size_t count, bool parallel, Body&& body) {
  if (!parallel) {
    for (std::size_t k = 0; k < count; ++k) body(k);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < count; ++k) body(k);
}

}  // namespace vdwgran
