// What the CPU offers beyond the baseline x86-64 the library is built for. The wider loops
// are compiled for their instruction sets (gnu::target) and chosen at run time where these
// say yes; every form gives the same bits.
#pragma once

namespace vdwgran {

inline bool cpu_has_avx2() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

// The AVX-512 subsets the loops use: F, DQ, VL, BW.
inline bool cpu_has_avx512() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
  return false;
#endif
}

}  // namespace vdwgran
