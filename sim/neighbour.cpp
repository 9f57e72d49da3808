#include "sim/neighbour.hpp"

#include <algorithm>
#include <cmath>

namespace vdwgran {
namespace {

// The distinct cells at offsets -1, 0, +1 from c along a side of n cells (periodic or not).
int neighbour_cells(int c, int n, bool periodic, int out[3]) {
  int k = 0;
  for (int o = -1; o <= 1; ++o) {
    int cc = c + o;
    if (periodic) cc = (cc + n) % n;
    else if (cc < 0 || cc >= n) continue;
    bool seen = false;
    for (int m = 0; m < k; ++m) seen |= out[m] == cc;
    if (!seen) out[k++] = cc;
  }
  for (int a = 1; a < k; ++a)  // at most three entries: insertion sort
    for (int b = a; b > 0 && out[b - 1] > out[b]; --b) std::swap(out[b - 1], out[b]);
  return k;
}

}  // namespace

void NeighbourList::build_lists(const State& s, std::vector<std::uint32_t>& list,
                                std::vector<std::uint32_t>& count, std::size_t& stride) const {
  const std::size_t n = s.size();
  const double rc = reach_ + skin_, rc2 = rc * rc;
  double zmin = 0, zmax = 0;
  if (n) {
    auto [lo, hi] = std::minmax_element(s.z.begin(), s.z.end());
    zmin = *lo, zmax = *hi;
  }
  const int ncx = std::max(1, int(box_.lx / rc)), ncy = std::max(1, int(box_.ly / rc));
  const int ncz = std::max(1, int((zmax - zmin) / rc) + 1);
  const double sx = ncx / box_.lx, sy = ncy / box_.ly, sz = 1.0 / rc;
  auto cell_of = [&](std::size_t i, int& cx, int& cy, int& cz) {
    cx = std::min(ncx - 1, int(s.x[i] * sx));
    cy = std::min(ncy - 1, int(s.y[i] * sy));
    cz = std::min(ncz - 1, int((s.z[i] - zmin) * sz));
  };

  // Counting sort of particles into cells, in index order within a cell.
  const std::size_t ncell = std::size_t(ncx) * ncy * ncz;
  std::vector<std::uint32_t> start(ncell + 1, 0), members(n);
  std::vector<std::uint32_t> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    int cx, cy, cz;
    cell_of(i, cx, cy, cz);
    cell[i] = std::uint32_t((std::size_t(cz) * ncy + cy) * ncx + cx);
    ++start[cell[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[cell[i]]++] = std::uint32_t(i);
  }

  count.assign(n, 0);
  bool overflow = true;
  while (overflow) {
    overflow = false;
    list.assign(n * stride, 0);
#pragma omp parallel for schedule(static) reduction(|| : overflow)
    for (std::size_t i = 0; i < n; ++i) {
      int cx, cy, cz;
      cell_of(i, cx, cy, cz);
      int ox[3], oy[3], oz[3];
      int nx = neighbour_cells(cx, ncx, true, ox), ny = neighbour_cells(cy, ncy, true, oy);
      int nz = neighbour_cells(cz, ncz, false, oz);
      std::uint32_t k = 0;
      std::uint32_t* out = list.data() + i * stride;
      for (int a = 0; a < nz; ++a)
        for (int b = 0; b < ny; ++b)
          for (int c = 0; c < nx; ++c) {
            std::size_t cc = (std::size_t(oz[a]) * ncy + oy[b]) * ncx + ox[c];
            for (std::uint32_t m = start[cc]; m < start[cc + 1]; ++m) {
              std::uint32_t j = members[m];
              if (j == i) continue;
              double dx = PeriodicBox::wrap_delta(s.x[j] - s.x[i], box_.lx);
              double dy = PeriodicBox::wrap_delta(s.y[j] - s.y[i], box_.ly);
              double dz = s.z[j] - s.z[i];
              if (dx * dx + dy * dy + dz * dz < rc2) {
                if (k < stride) out[k] = j;
                ++k;
              }
            }
          }
      count[i] = k;
      if (k > stride) overflow = true;
    }
    if (overflow) {
      std::uint32_t most = *std::max_element(count.begin(), count.end());
      stride = std::max<std::size_t>(2 * stride, most + 4);
    }
  }
}

void NeighbourList::build(const State& s) {
  const std::size_t n = s.size();
  if (stride_ == 0) stride_ = 16;
  std::vector<std::uint32_t> list, count;
  std::size_t stride = stride_;
  build_lists(s, list, count, stride);

  // Carry the contact flag of every pair that was already listed.
  std::vector<std::uint8_t> touching(n * stride, 0);
  if (!touching_.empty()) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t* old = &list_[i * stride_];
      for (std::uint32_t k = 0; k < count[i]; ++k) {
        std::uint32_t j = list[i * stride + k];
        for (std::uint32_t m = 0; m < count_[i]; ++m)
          if (old[m] == j) {
            touching[i * stride + k] = touching_[i * stride_ + m];
            break;
          }
      }
    }
  }
  list_.swap(list);
  count_.swap(count);
  touching_.swap(touching);
  stride_ = stride;
  ref_x_ = s.x, ref_y_ = s.y, ref_z_ = s.z;
  ++builds_;
}

void NeighbourList::restore(const State& reference, const std::vector<std::uint8_t>& flags, long builds) {
  stride_ = stride_ ? stride_ : 16;
  std::size_t stride = stride_;
  build_lists(reference, list_, count_, stride);
  stride_ = stride;
  touching_ = flags;
  touching_.resize(reference.size() * stride_, 0);
  ref_x_ = reference.x, ref_y_ = reference.y, ref_z_ = reference.z;
  builds_ = builds;
}

double NeighbourList::max_displacement_sq(const State& s) const {
  double worst = 0;
  const std::size_t n = s.size();
#pragma omp parallel for schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < n; ++i) {
    double dx = PeriodicBox::wrap_delta(s.x[i] - ref_x_[i], box_.lx);
    double dy = PeriodicBox::wrap_delta(s.y[i] - ref_y_[i], box_.ly);
    double dz = s.z[i] - ref_z_[i];
    worst = std::max(worst, dx * dx + dy * dy + dz * dz);
  }
  return worst;
}

}  // namespace vdwgran
