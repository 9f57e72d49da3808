#include "sim/neighbour.hpp"

#include <algorithm>
#include <cmath>

namespace vdwgran {
namespace {

// The distinct cells at offsets -1, 0, +1 from c along a side of n cells (periodic or not),
// in increasing order.
int neighbour_cells(int c, int n, bool periodic, int out[3]) {
  int k = 0;
  for (int o = -1; o <= 1; ++o) {
    int cc = c + o;
    if (periodic)
      cc = (cc + n) % n;
    else if (cc < 0 || cc >= n)
      continue;
    bool seen = false;
    for (int m = 0; m < k; ++m) seen |= out[m] == cc;
    if (!seen) out[k++] = cc;
  }
  for (int a = 1; a < k; ++a)  // at most three entries: insertion sort
    for (int b = a; b > 0 && out[b - 1] > out[b]; --b) std::swap(out[b - 1], out[b]);
  return k;
}

}  // namespace

// Cells of side >= reach + skin over x in [0, Lx), y in [0, Ly), z over the particles' span.
struct NeighbourList::Grid {
  int ncx, ncy, ncz;
  double sx, sy, sz, zmin;
  std::size_t cells() const { return std::size_t(ncx) * ncy * ncz; }
  void cell_of(double x, double y, double z, int& cx, int& cy, int& cz) const {
    cx = std::min(ncx - 1, int(x * sx));
    cy = std::min(ncy - 1, int(y * sy));
    cz = std::min(ncz - 1, int((z - zmin) * sz));
  }
  std::uint32_t index(int cx, int cy, int cz) const {
    return std::uint32_t((std::size_t(cz) * ncy + cy) * ncx + cx);
  }
};

NeighbourList::Grid NeighbourList::grid(const State& s) const {
  const double rc = reach_ + skin_;
  double zmin = 0, zmax = 0;
  if (s.size()) {
    auto [lo, hi] = std::minmax_element(s.z.begin(), s.z.end());
    zmin = *lo, zmax = *hi;
  }
  Grid g;
  g.ncx = std::max(1, int(box_.lx / rc));
  g.ncy = std::max(1, int(box_.ly / rc));
  g.ncz = std::max(1, int((zmax - zmin) / rc) + 1);
  g.sx = g.ncx / box_.lx, g.sy = g.ncy / box_.ly, g.sz = 1.0 / rc, g.zmin = zmin;
  return g;
}

// Counting sort of the slots into cells: order[] lists the slots cell by cell, `start` the
// first position of each cell.
static std::vector<std::uint32_t> sort_into_cells(const State& s, const NeighbourList::Grid& g,
                                                  std::vector<std::uint32_t>& start) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> cell(n), order(n);
  start.assign(g.cells() + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    g.cell_of(s.x[i], s.y[i], s.z[i], cx, cy, cz);
    cell[i] = g.index(cx, cy, cz);
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < g.cells(); ++c) start[c + 1] += start[c];
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = std::uint32_t(i);
  return order;
}

std::vector<std::uint32_t> NeighbourList::spatial_order(const State& s) const {
  std::vector<std::uint32_t> start;
  return sort_into_cells(s, grid(s), start);
}

// Two passes over the same cells: count each row, then fill it at its offset.
void NeighbourList::build_rows(const State& s) {
  const std::size_t n = s.size();
  const double rc2 = (reach_ + skin_) * (reach_ + skin_);
  const Grid g = grid(s);
  std::vector<std::uint32_t> start;
  const std::vector<std::uint32_t> members = sort_into_cells(s, g, start);

  // Visits the partners j > i of i within reach + skin, in a fixed order.
  auto for_partners = [&](std::size_t i, auto&& visit) {
    int cx, cy, cz;
    g.cell_of(s.x[i], s.y[i], s.z[i], cx, cy, cz);
    int ox[3], oy[3], oz[3];
    const int nx = neighbour_cells(cx, g.ncx, true, ox), ny = neighbour_cells(cy, g.ncy, true, oy);
    const int nz = neighbour_cells(cz, g.ncz, false, oz);
    for (int a = 0; a < nz; ++a)
      for (int b = 0; b < ny; ++b)
        for (int c = 0; c < nx; ++c) {
          const std::uint32_t cc = g.index(ox[c], oy[b], oz[a]);
          for (std::uint32_t m = start[cc]; m < start[cc + 1]; ++m) {
            const std::uint32_t j = members[m];
            if (j <= i) continue;  // half list: the pair belongs to its lower slot
            const double dx = PeriodicBox::wrap_delta(s.x[j] - s.x[i], box_.lx);
            const double dy = PeriodicBox::wrap_delta(s.y[j] - s.y[i], box_.ly);
            const double dz = s.z[j] - s.z[i];
            if (dx * dx + dy * dy + dz * dz < rc2) visit(j);
          }
        }
  };

  offset_.assign(n + 1, 0);
  const bool parallel = n >= kParallelMin;
  parallel_for(n, parallel, [&](std::size_t i) {
    std::uint32_t k = 0;
    for_partners(i, [&](std::uint32_t) { ++k; });
    offset_[i + 1] = k;
  });
  for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
  list_.resize(offset_[n]);
  parallel_for(n, parallel, [&](std::size_t i) {
    std::uint32_t* out = list_.data() + offset_[i];  // (list_ may be empty)
    for_partners(i, [&](std::uint32_t j) { *out++ = j; });
  });
}

void NeighbourList::build(const State& s, const std::vector<std::uint32_t>* order) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> old_offset, old_list;
  old_offset.swap(offset_);
  old_list.swap(list_);
  build_rows(s);

  // Carry the contact flag of every pair that was already listed.
  std::vector<std::uint8_t> touching(list_.size(), 0);
  if (!touching_.empty()) {
    parallel_for(n, n >= kParallelMin, [&](std::size_t i) {
      const std::uint32_t oi = order ? (*order)[i] : std::uint32_t(i);  // slots at the last build
      for (std::size_t e = offset_[i]; e < offset_[i + 1]; ++e) {
        const std::uint32_t oj = order ? (*order)[list_[e]] : list_[e];
        const std::uint32_t lo = std::min(oi, oj), hi = std::max(oi, oj);  // where it was listed
        for (std::size_t m = old_offset[lo]; m < old_offset[lo + 1]; ++m)
          if (old_list[m] == hi) {
            touching[e] = touching_[m];
            break;
          }
      }
    });
  }
  touching_.swap(touching);
  build_reverse();
  ref_x_ = s.x, ref_y_ = s.y, ref_z_ = s.z;
  ++builds_;
}

void NeighbourList::build_reverse() {
  const std::size_t n = offset_.empty() ? 0 : offset_.size() - 1;
  reverse_offset_.assign(n + 1, 0);
  for (std::uint32_t j : list_) ++reverse_offset_[j + 1];
  for (std::size_t j = 0; j < n; ++j) reverse_offset_[j + 1] += reverse_offset_[j];
  reverse_.resize(list_.size());
  std::vector<std::uint32_t> fill(reverse_offset_.begin(), reverse_offset_.end() - 1);
  for (std::size_t e = 0; e < list_.size(); ++e)
    reverse_[fill[list_[e]]++] = std::uint32_t(e);  // increasing e
  owner_.resize(list_.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = offset_[i]; e < offset_[i + 1]; ++e) owner_[e] = std::uint32_t(i);
}

void NeighbourList::restore(const State& reference, const std::vector<std::uint8_t>& flags,
                            long builds) {
  build_rows(reference);
  touching_ = flags;
  touching_.resize(list_.size(), 0);
  build_reverse();
  ref_x_ = reference.x, ref_y_ = reference.y, ref_z_ = reference.z;
  builds_ = builds;
}

double NeighbourList::max_displacement_sq(const State& s) const {
  double worst = 0;
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = PeriodicBox::wrap_delta(s.x[i] - ref_x_[i], box_.lx);
    const double dy = PeriodicBox::wrap_delta(s.y[i] - ref_y_[i], box_.ly);
    const double dz = s.z[i] - ref_z_[i];
    worst = std::max(worst, dx * dx + dy * dy + dz * dz);
  }
  return worst;
}

}  // namespace vdwgran
