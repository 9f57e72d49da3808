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
  std::array<double, 3> lo{}, size{};
  for (int k = 0; k < 3; ++k) {
    double extent = box.length[k];
    lo[k] = 0.0;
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
      extent = mx - mn;
    }
    n_[k] = std::max(1, static_cast<int>(std::floor(extent / cutoff)));
    n_[k] = std::min(n_[k], 1024);  // a far-flung stray point must not explode the grid
    size[k] = (extent > 0.0 ? extent : 1.0) / n_[k];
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

  // Each unordered pair of neighbouring cells once: wrap the 27 offsets, drop duplicates
  // (a periodic direction with fewer than three cells maps several offsets to one cell).
  upper_neighbours_.assign(n_cells, {});
  for (int cz = 0; cz < n_[2]; ++cz) {
    for (int cy = 0; cy < n_[1]; ++cy) {
      for (int cx = 0; cx < n_[0]; ++cx) {
        const int a = cell_index(cx, cy, cz);
        std::vector<int>& list = upper_neighbours_[a];
        for (int dz = -1; dz <= 1; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              int c[3] = {cx + dx, cy + dy, cz + dz};
              bool inside = true;
              for (int k = 0; k < 3; ++k) {
                if (box.periodic[k]) {
                  c[k] = (c[k] + n_[k]) % n_[k];
                } else if (c[k] < 0 || c[k] >= n_[k]) {
                  inside = false;
                }
              }
              if (!inside) continue;
              const int b = cell_index(c[0], c[1], c[2]);
              if (b >= a) list.push_back(b);
            }
          }
        }
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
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
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  return pairs;
}

}  // namespace vdwgran::analysis
