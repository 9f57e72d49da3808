// The state of the system: structure-of-arrays, SI units (m, m/s, N, J).
// x and y are wrapped into [0, Lx) and [0, Ly) at each neighbour-list rebuild (in between they
// may stray by half the skin); z lies between the walls.
// Storage is re-ordered along space at neighbour-list rebuilds (for memory locality); `id`
// is each particle's permanent number, the order of the initial state and of every output.
#pragma once
#include <cstdint>
#include <vector>

#include "sim/parallel.hpp"

namespace vdwgran {

// Sums over particles are taken block by block (blocks of this many storage slots, each
// summed in slot order) and then over blocks in order: the same bits for any thread count.
inline constexpr std::size_t kSumBlock = 256;

// The energy books (PHYSICS.md "Energy bookkeeping"), accumulated every step by the
// trapezoid rule from the total powers of consecutive force evaluations.
struct Books {
  double wall_work = 0;          // J, work of the wall forces on the particles
  double dissipated = 0;         // J, taken by the pair and wall dashpots
  double wall_power_prev = 0;    // W, at the previous force evaluation
  double dissipation_prev = 0;   // W, at the previous force evaluation
  std::uint64_t collisions = 0;       // new pair contacts
  std::uint64_t wall_collisions = 0;  // new wall contacts
};

struct State {
  long step = 0;
  std::vector<std::uint32_t> id;   // permanent particle number of each storage slot
  std::vector<double> x, y, z;     // positions, m
  std::vector<double> vx, vy, vz;  // velocities at the full step, m/s
  std::vector<double> fx, fy, fz;  // forces of the last evaluation, N
  std::vector<std::uint8_t> wall_touching;  // bit 0 bottom, bit 1 top, at the last evaluation
  Books books;

  std::size_t size() const { return x.size(); }
  // Storage slot of each particle id (the inverse of `id`).
  std::vector<std::uint32_t> slots() const {
    std::vector<std::uint32_t> slot(id.size());
    for (std::size_t i = 0; i < id.size(); ++i) slot[id[i]] = std::uint32_t(i);
    return slot;
  }
  // Re-orders every per-particle array: new slot i takes old slot order[i].
  // `also`: more per-slot arrays to re-order with them. One array per task on the threads.
  void permute(const std::vector<std::uint32_t>& order, std::vector<std::vector<double>*> also = {}) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz}) also.push_back(v);
    parallel_for(also.size() + 2, order.size() >= kParallelMin, [&](std::size_t k) {
      if (k < also.size()) permute_array(*also[k], order);
      else if (k == also.size()) permute_array(id, order);
      else permute_array(wall_touching, order);
    });
  }
  template <class T>
  static void permute_array(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
    std::vector<T> out(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[order[i]];
    v.swap(out);
  }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz}) v->assign(n, 0.0);
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) id[i] = std::uint32_t(i);
    wall_touching.assign(n, 0);
  }
};

}  // namespace vdwgran
