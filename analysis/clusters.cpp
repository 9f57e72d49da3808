#include "analysis/clusters.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vdwgran::analysis {

Clusters find_clusters(const Box& box, std::size_t n, const std::vector<Pair>& bonds,
                       const std::vector<std::uint8_t>& member,
                       const std::vector<std::uint8_t>& use_bond) {
  // Adjacency in CSR form, each edge stored from both ends with its separation.
  std::vector<int> start(n + 1, 0);
  auto usable = [&](std::size_t k) {
    const Pair& b = bonds[k];
    return (use_bond.empty() || use_bond[k]) && member[b.i] && member[b.j];
  };
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!usable(k)) continue;
    ++start[bonds[k].i + 1];
    ++start[bonds[k].j + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<int> neighbour(start[n]);
  std::vector<Vec3> step(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!usable(k)) continue;
    const Pair& b = bonds[k];
    neighbour[fill[b.i]] = b.j;
    step[fill[b.i]++] = b.separation;
    neighbour[fill[b.j]] = b.i;
    step[fill[b.j]++] = Vec3{-b.separation.x, -b.separation.y, -b.separation.z};
  }

  // Breadth-first from the smallest unvisited member; raw ids in order of discovery.
  std::vector<int> raw(n, -1);
  std::vector<Vec3> unwrapped(n);
  std::vector<int> raw_size;
  std::vector<std::array<bool, 3>> raw_spans;
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (!member[seed] || raw[seed] >= 0) continue;
    const int id = static_cast<int>(raw_size.size());
    std::array<bool, 3> spans{false, false, false};
    queue.assign(1, static_cast<int>(seed));
    raw[seed] = id;
    unwrapped[seed] = Vec3{};
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int i = queue[head];
      for (int e = start[i]; e < start[i + 1]; ++e) {
        const int j = neighbour[e];
        const Vec3 here = unwrapped[i] + step[e];
        if (raw[j] < 0) {
          raw[j] = id;
          unwrapped[j] = here;
          queue.push_back(j);
        } else {
          // A second path to j that arrives at another image of it: the cluster wraps.
          for (int k = 0; k < 3; ++k) {
            if (box.periodic[k] && std::abs(here[k] - unwrapped[j][k]) > 0.5 * box.length[k]) {
              spans[k] = true;
            }
          }
        }
      }
    }
    raw_size.push_back(static_cast<int>(queue.size()));
    raw_spans.push_back(spans);
  }

  std::vector<int> order(raw_size.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return raw_size[a] > raw_size[b]; });
  std::vector<int> rank(order.size());
  Clusters out;
  for (std::size_t r = 0; r < order.size(); ++r) {
    rank[order[r]] = static_cast<int>(r);
    out.size.push_back(raw_size[order[r]]);
    out.spans.push_back(raw_spans[order[r]]);
  }
  out.label.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (raw[i] >= 0) out.label[i] = rank[raw[i]];
  }
  return out;
}

}  // namespace vdwgran::analysis
