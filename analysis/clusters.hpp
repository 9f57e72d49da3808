// Connected clusters of particles joined by bonds, with deterministic labels.
//
// Label 0 is the largest cluster, then by decreasing size; equal sizes are ordered by their
// smallest particle index. Particles outside the member set get label -1. A cluster
// percolates along a periodic direction when it connects to its own periodic image there
// (it wraps around the box), found while unwrapping it breadth-first.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "analysis/neighbors.hpp"

namespace vdwgran::analysis {

struct Clusters {
  std::vector<int> label;                  // per particle, -1 if not a member
  std::vector<int> size;                   // per label, decreasing
  std::vector<std::array<bool, 3>> spans;  // per label: percolates along x, y, z
  int largest() const { return size.empty() ? 0 : size[0]; }
};

// member[i]: particle i may belong to a cluster; use_bond[k]: bond k joins its two ends
// (when both are members). Empty use_bond means every bond.
Clusters find_clusters(const Box& box, std::size_t n_particles, const std::vector<Pair>& bonds,
                       const std::vector<std::uint8_t>& member,
                       const std::vector<std::uint8_t>& use_bond = {});

}  // namespace vdwgran::analysis
