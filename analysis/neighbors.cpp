#include "analysis/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vdwgran::analysis {

CellList::CellList(const Box& box, const Positions& positions, double cutoff)
    : box_(box), positions_(positions), cutoff2_(cutoff * cutoff) {
  if (!(cutoff > 0.0)) throw std::invalid_argument("neighbour cutoff must be > 0");
  // Cells span [lo, lo + n * size) along each direction; periodic ones span the box, walled
  // ones the range the points actually occupy (points may sit slightly outside [0, L]).
  std::array<double, 3> lo{}, extent{}, size{};
  for (int k = 0; k < 3; ++k) {
    extent[k] = box.length[k];
    if (box.periodic[k]) {
      if (!(cutoff <= 0.5 * box.length[k])) {
        throw std::invalid_argument("neighbour cutoff " + std::to_string(cutoff) +
                                    " d exceeds half the periodic box length " +
                                    std::to_string(box.length[k]) + " d");
      }
    } else if (!positions.empty()) {
      double mn = positions[0][k], mx = positions[0][k];
      for (const Vec3& p : positions) {
        mn = std::min(mn, p[k]);
        mx = std::max(mx, p[k]);
      }
      lo[k] = mn;
      extent[k] = mx - mn;
    }
  }
  // Half-size cells with a 5-cell stencil visit 1.7x fewer far pairs than a 3-cell one; worth
  // it when such a cell holds a few points on average and every periodic direction has room
  // for 5 distinct cells.
  auto cells_along = [&](int k, int reach) {
    return std::clamp(static_cast<int>(std::floor(extent[k] * reach / cutoff)), 1, 1024);
  };
  double volume = 1.0;
  for (int k = 0; k < 3; ++k) volume *= std::max(extent[k], cutoff);
  const double per_half_cell = positions.size() / volume * std::pow(0.5 * cutoff, 3);
  reach_ = per_half_cell >= 4.0 ? 2 : 1;
  for (int k = 0; k < 3; ++k) {
    if (box.periodic[k] && cells_along(k, 2) < 5) reach_ = 1;
  }
  use_shifts_ = true;
  for (int k = 0; k < 3; ++k) n_[k] = cells_along(k, reach_);
  // Memory and time follow the cells as well as the points: a sparse gas in a big box gets
  // coarser cells (larger cells find the same pairs), at most a few per point.
  const double max_cells = std::max(4096.0, 8.0 * static_cast<double>(positions.size()));
  while (double(n_[0]) * n_[1] * n_[2] > max_cells) {
    const int k = int(std::max_element(n_.begin(), n_.end()) - n_.begin());
    n_[k] = std::max(1, n_[k] / 2);
  }
  for (int k = 0; k < 3; ++k) {
    size[k] = (extent[k] > 0.0 ? extent[k] : 1.0) / n_[k];
    // With fewer than 2 reach + 1 cells, two stencil offsets reach the same cell.
    if (box.periodic[k] && n_[k] < 2 * reach_ + 1) use_shifts_ = false;
  }

  const int n_cells = n_[0] * n_[1] * n_[2];
  std::vector<int> cell_of(positions.size());
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    int c[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = static_cast<int>(std::floor((positions[i][k] - lo[k]) / size[k]));
      c[k] = std::clamp(c[k], 0, n_[k] - 1);
    }
    cell_of[i] = cell_index(c[0], c[1], c[2]);
    ++cell_start_[cell_of[i] + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_members_.resize(positions.size());
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    cell_members_[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }

  // Each unordered pair of neighbouring cells once (the one with the larger index is the
  // neighbour), with the periodic shift that brings it next to the cell.
  upper_neighbours_.assign(n_cells, {});
  const int r = reach_;
  for (int cz = 0; cz < n_[2]; ++cz) {
    for (int cy = 0; cy < n_[1]; ++cy) {
      for (int cx = 0; cx < n_[0]; ++cx) {
        const int a = cell_index(cx, cy, cz);
        std::vector<NeighbourCell>& list = upper_neighbours_[a];
        for (int dz = -r; dz <= r; ++dz) {
          for (int dy = -r; dy <= r; ++dy) {
            for (int dx = -r; dx <= r; ++dx) {
              int c[3] = {cx + dx, cy + dy, cz + dz};
              Vec3 shift{};
              bool inside = true;
              for (int k = 0; k < 3; ++k) {
                if (box.periodic[k]) {
                  const int wrapped = ((c[k] % n_[k]) + n_[k]) % n_[k];
                  if (use_shifts_) shift[k] = box.length[k] * ((c[k] - wrapped) / n_[k]);
                  c[k] = wrapped;
                } else if (c[k] < 0 || c[k] >= n_[k]) {
                  inside = false;
                }
              }
              if (!inside) continue;
              const int b = cell_index(c[0], c[1], c[2]);
              if (b < a) continue;
              if (!use_shifts_ &&
                  std::any_of(list.begin(), list.end(),
                              [&](const NeighbourCell& e) { return e.cell == b; })) {
                continue;  // minimum image covers every offset that lands on b
              }
              list.push_back(NeighbourCell{b, shift});
            }
          }
        }
        std::sort(list.begin(), list.end(),
                  [](const NeighbourCell& x, const NeighbourCell& y) { return x.cell < y.cell; });
      }
    }
  }
}

std::vector<Pair> find_pairs(const Box& box, const Positions& positions, double cutoff) {
  std::vector<Pair> pairs;
  CellList cells(box, positions, cutoff);
  cells.for_each_pair([&](std::int32_t i, std::int32_t j, Vec3 d, double r2) {
    pairs.push_back(Pair{i, j, d, std::sqrt(r2)});
  });
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return pairs;
}

NeighbourLists::NeighbourLists(std::size_t n, const std::vector<Pair>& pairs)
    : start_(n + 1, 0), entries_(2 * pairs.size()) {
  for (const Pair& p : pairs) {
    ++start_[p.i + 1];
    ++start_[p.j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start_[i + 1] += start_[i];
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (const Pair& p : pairs) {
    const double r2 = dot(p.separation, p.separation);
    entries_[fill[p.i]++] = Neighbour{p.j, r2, p.separation};
    entries_[fill[p.j]++] =
        Neighbour{p.i, r2, Vec3{-p.separation.x, -p.separation.y, -p.separation.z}};
  }
  auto closer = [](const Neighbour& a, const Neighbour& b) {
    return a.distance_squared != b.distance_squared ? a.distance_squared < b.distance_squared
                                                    : a.j < b.j;
  };
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(entries_.begin() + start_[i], entries_.begin() + start_[i + 1], closer);
  }
}

}  // namespace vdwgran::analysis
