// The pair loop's vectors: a few doubles, one per lane of a group of the transposed neighbour
// list (neighbour.hpp), as GCC vector types, one per instruction set: Lanes2 (SSE2, the
// baseline x86-64), Lanes4 (AVX2), Lanes8 (AVX-512). The pair laws (pair_laws.hpp) and the pair
// loop (pair_kernel.hpp) are templates over their number type R, written once: R = double for
// one pair, or one of these for a vector of pairs. Comparisons give bool, or a mask vector (-1
// where true, 0 where false), and `m ? a : b` selects with either.
//
// GCC lowers a function's vector operations for the instruction set that function is compiled
// for, before inlining it anywhere: code on Lanes4 and Lanes8 is compiled in translation units
// of its own built for AVX2 and AVX-512 (pair_loop_avx2.cpp, pair_loop_avx512.cpp), and each
// type is used in one translation unit only, so that no function on it is shared between
// translation units compiled for different instruction sets.
//
// Constants enter a comparison or a select as vectors, through splat<R>(c): GCC 12 does a
// vector comparison or select with a scalar operand lane by lane. Arithmetic with a scalar
// operand (k * delta) is done on the vectors. Each lane does the IEEE operations of the scalar
// code: the same bits.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>

// Vectors passed by value to functions that are all inline: the ABI note GCC gives for 32- and
// 64-byte vectors does not concern them.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace vdwgran {

using Lanes2 = double __attribute__((vector_size(16)));
using Lanes4 = double __attribute__((vector_size(32)));
using Lanes8 = double __attribute__((vector_size(64)));

// What goes with R: its width (lanes), the integers of a lane (indices, contact states) and
// the masks its comparisons give.
template <class R>
struct LaneTypes;
template <>
struct LaneTypes<double> {
  static constexpr std::size_t kWidth = 1;
  using Word = std::uint64_t;
  using Mask = bool;
};
template <>
struct LaneTypes<Lanes2> {
  static constexpr std::size_t kWidth = 2;
  using Word = std::uint64_t __attribute__((vector_size(16)));
  using Mask = std::int64_t __attribute__((vector_size(16)));
};
template <>
struct LaneTypes<Lanes4> {
  static constexpr std::size_t kWidth = 4;
  using Word = std::uint64_t __attribute__((vector_size(32)));
  using Mask = std::int64_t __attribute__((vector_size(32)));
};
template <>
struct LaneTypes<Lanes8> {
  static constexpr std::size_t kWidth = 8;
  using Word = std::uint64_t __attribute__((vector_size(64)));
  using Mask = std::int64_t __attribute__((vector_size(64)));
};

// c in every lane: c - (+0.0) is c for every c, -0.0 included.
template <class R>
inline R splat(double c) {
  return c - R{};
}

// Consecutive values from p, one or a vector of them (T says which).
template <class T, class E>
inline T load_lanes(const E* p) {
  if constexpr (sizeof(T) == sizeof(E)) {
    return T(*p);
  } else {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
}
template <class T, class E>
inline void store_lanes(E* p, T v) {
  if constexpr (sizeof(T) == sizeof(E))
    *p = E(v);
  else
    std::memcpy(p, &v, sizeof v);
}

// v at the indices j[0], j[1], ...: loads put together, as a vector's initialiser (which GCC
// builds as a tree of inserts; element by element it would be a chain), without the gather
// instruction, which is slower than the loads on the CPUs measured.
template <class R, std::size_t... l>
inline R gather_lanes(const double* v, const std::uint64_t* j, std::index_sequence<l...>) {
  return R{v[j[l]]...};
}
template <class R>
inline R gather_lanes(const double* v, const std::uint64_t* j) {
  if constexpr (LaneTypes<R>::kWidth == 1)
    return v[*j];
  else
    return gather_lanes<R>(v, j, std::make_index_sequence<LaneTypes<R>::kWidth>{});
}

// sqrt per lane (one instruction for a vector: the compiler vectorises the lanes').
template <class R>
inline R lane_sqrt(R r2) {
  if constexpr (LaneTypes<R>::kWidth == 1) {
    return std::sqrt(r2);
  } else {
    R r;
    for (std::size_t l = 0; l < LaneTypes<R>::kWidth; ++l) r[l] = std::sqrt(r2[l]);
    return r;
  }
}

}  // namespace vdwgran
