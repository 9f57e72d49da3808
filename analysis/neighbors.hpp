// Pairs of points closer than a cutoff, found with a cell list in O(N).
//
// Each unordered pair {i, j} is reported once, with the minimum-image separation
// r_j - r_i. The order of the reported pairs depends only on the positions, never on
// threads, so everything built on it is deterministic.
#pragma once
#include <cstdint>
#include <vector>

#include "analysis/geometry.hpp"

namespace vdwgran::analysis {

struct Pair {
  std::int32_t i = 0, j = 0;  // i < j
  Vec3 separation;            // minimum image of r_j - r_i
  double distance = 0.0;
};

class CellList {
 public:
  // cutoff must not exceed half the box length along every periodic direction, so that at
  // most one image of a point lies within it (throws std::invalid_argument otherwise).
  CellList(const Box& box, const Positions& positions, double cutoff);

  // Calls visit(i, j, separation, distance_squared) for every pair with distance < cutoff.
  template <class Visit>
  void for_each_pair(Visit&& visit) const;

  // How the search is laid out (tests cover each layout).
  int reach() const { return reach_; }
  bool uses_shifts() const { return use_shifts_; }

 private:
  int cell_index(int cx, int cy, int cz) const { return (cz * n_[1] + cy) * n_[0] + cx; }

  struct NeighbourCell {
    int cell;
    Vec3 shift;  // added to the neighbour's positions: its periodic image next to this cell
  };

  const Box& box_;
  const Positions& positions_;
  double cutoff2_;
  std::array<int, 3> n_{1, 1, 1};
  int reach_ = 1;                // cells of at least cutoff/reach, stencil of 2 reach + 1 per axis
  bool use_shifts_ = true;       // else (few cells per periodic axis) minimum image per pair
  std::vector<int> cell_start_;  // CSR over cells, members in index order
  std::vector<std::int32_t> cell_members_;
  std::vector<std::vector<NeighbourCell>> upper_neighbours_;  // each cell pair once
};

// All pairs closer than cutoff, sorted by (i, j).
std::vector<Pair> find_pairs(const Box& box, const Positions& positions, double cutoff);

// The neighbours of every particle in a list of pairs, nearest first: ordered by distance,
// then by index, so the order (and everything built on it) does not depend on the order of
// the pairs.
class NeighbourLists {
 public:
  struct Neighbour {
    std::int32_t j = 0;
    double distance_squared = 0.0;
    Vec3 separation;  // minimum image of r_j - r_i
  };

  NeighbourLists(std::size_t n_particles, const std::vector<Pair>& pairs);

  std::size_t size() const { return start_.size() - 1; }
  int count(std::size_t i) const { return start_[i + 1] - start_[i]; }
  const Neighbour* of(std::size_t i) const { return &entries_[start_[i]]; }

 private:
  std::vector<int> start_;  // CSR over particles
  std::vector<Neighbour> entries_;
};

template <class Visit>
void CellList::for_each_pair(Visit&& visit) const {
  const int n_cells = static_cast<int>(upper_neighbours_.size());
  for (int a = 0; a < n_cells; ++a) {
    for (const NeighbourCell& nb : upper_neighbours_[a]) {
      const int b = nb.cell;
      for (int p = cell_start_[a]; p < cell_start_[a + 1]; ++p) {
        const std::int32_t i = cell_members_[p];
        const Vec3 ri = positions_[i] - nb.shift;
        const int q_begin = (a == b) ? p + 1 : cell_start_[b];
        for (int q = q_begin; q < cell_start_[b + 1]; ++q) {
          const std::int32_t j = cell_members_[q];
          const Vec3 d = use_shifts_ ? positions_[j] - ri : box_.minimum_image(positions_[j] - ri);
          const double r2 = dot(d, d);
          if (r2 < cutoff2_) {
            if (i < j) {
              visit(i, j, d, r2);
            } else {
              visit(j, i, Vec3{-d.x, -d.y, -d.z}, r2);
            }
          }
        }
      }
    }
  }
}

}  // namespace vdwgran::analysis
