#include "sim/neighbour.hpp"

#include <algorithm>
#include <cmath>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <stdexcept>
#include <string>

#include "sim/cpu.hpp"

namespace vdwgran {
namespace {

// The distinct cells at offsets -1, 0, +1 from c along a periodic side of n cells, in
// increasing order.
int neighbour_cells(int c, int n, int out[3]) {
  int k = 0;
  if (n >= 3) {  // three distinct cells
    if (c == n - 1) out[k++] = 0;
    if (c > 0) out[k++] = c - 1;
    out[k++] = c;
    if (c + 1 < n) out[k++] = c + 1;
    if (c == 0) out[k++] = n - 1;
    return k;
  }
  for (int o = -1; o <= 1; ++o) {  // a periodic side of one or two cells
    const int cc = (c + o + n) % n;
    bool seen = false;
    for (int m = 0; m < k; ++m) seen |= out[m] == cc;
    if (!seen) out[k++] = cc;
  }
  for (int a = 1; a < k; ++a)  // at most three entries: insertion sort
    for (int b = a; b > 0 && out[b - 1] > out[b]; --b) std::swap(out[b - 1], out[b]);
  return k;
}

#if defined(__x86_64__)
// The slots j in [j0, j1) within rc2 of (xi, yi, zi), in order, into out; returns how many.
// Eight candidates at a time, by the same operations as the scalar scan (the minimum image
// as PeriodicBox::wrap_delta_select, then dx dx + dy dy + dz dz < rc2): the same list. The
// caller's runs start past i, so every j is a partner j > i.
[[gnu::target("avx512f,avx512dq,avx512vl,avx512bw")]] std::size_t scan_slots_avx512(
    std::uint32_t j0, std::uint32_t j1, double xi, double yi, double zi, const double* x,
    const double* y, const double* z, double lx, double ly, double rc2, std::uint32_t* out) {
  const __m512d vxi = _mm512_set1_pd(xi), vyi = _mm512_set1_pd(yi), vzi = _mm512_set1_pd(zi);
  const __m512d vlx = _mm512_set1_pd(lx), vly = _mm512_set1_pd(ly), vrc2 = _mm512_set1_pd(rc2);
  const __m512d hx = _mm512_set1_pd(0.5 * lx), hy = _mm512_set1_pd(0.5 * ly);
  const __m512d nhx = _mm512_set1_pd(-0.5 * lx), nhy = _mm512_set1_pd(-0.5 * ly);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t kept = 0;
  for (std::uint32_t j = j0; j < j1; j += 8) {
    const __mmask8 valid = j1 - j >= 8 ? __mmask8(0xff) : __mmask8((1u << (j1 - j)) - 1);
    const __m512d rx = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, x + j), vxi);
    const __m512d ry = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, y + j), vyi);
    const __m512d dz = _mm512_sub_pd(_mm512_maskz_loadu_pd(valid, z + j), vzi);
    // (d - (d > l/2 ? l : 0)) + (d < -l/2 ? l : -0): where a mask is off, d - (+0) and
    // d + (-0) are d, so the masked operations give the bits of the select.
    const __m512d ux = _mm512_mask_sub_pd(rx, _mm512_cmp_pd_mask(rx, hx, _CMP_GT_OQ), rx, vlx);
    const __m512d dx = _mm512_mask_add_pd(ux, _mm512_cmp_pd_mask(rx, nhx, _CMP_LT_OQ), ux, vlx);
    const __m512d uy = _mm512_mask_sub_pd(ry, _mm512_cmp_pd_mask(ry, hy, _CMP_GT_OQ), ry, vly);
    const __m512d dy = _mm512_mask_add_pd(uy, _mm512_cmp_pd_mask(ry, nhy, _CMP_LT_OQ), uy, vly);
    const __m512d r2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __mmask8 keep = _mm512_mask_cmp_pd_mask(valid, r2, vrc2, _CMP_LT_OQ);
    _mm256_mask_compressstoreu_epi32(out + kept, keep,
                                     _mm256_add_epi32(_mm256_set1_epi32(int(j)), lanes));
    kept += std::size_t(__builtin_popcount(keep));
  }
  return kept;
}
#endif

std::size_t& forced_group() {
  static std::size_t group = 0;
  return group;
}

}  // namespace

void NeighbourList::force_named_group(std::size_t group) {
  if (group != 0 && group != 1 && group != 2 && group != 4)
    throw std::invalid_argument("NeighbourList::force_named_group: " + std::to_string(group) +
                                " is not 0, 1, 2 or 4");
  forced_group() = group;
}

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

std::vector<std::uint32_t> NeighbourList::spatial_order(const State& s) {
  sorted_grid_ = grid(s);
  sorted_ = true;
  return sort_into_cells(s, sorted_grid_, sorted_start_);
}

// One pass: each block of rows is filled into its own buffer (the rows' lengths are not known
// in advance), then the buffers are concatenated in block order.
void NeighbourList::build_rows(const State& s, bool in_sorted_order) {
  const std::size_t n = s.size();
  const double rc2 = (reach_ + skin_) * (reach_ + skin_);
  // Re-ordered by the last spatial_order, the slots are in cell order already: the same
  // cells, and member p is slot p (the sort is stable).
  const Grid g = in_sorted_order ? sorted_grid_ : grid(s);
  std::vector<std::uint32_t> start, members;
  if (in_sorted_order) {
    start.swap(sorted_start_);
    members.resize(n);
    for (std::size_t p = 0; p < n; ++p) members[p] = std::uint32_t(p);
  } else {
    members = sort_into_cells(s, g, start);
  }
  const double *const x = s.x.data(), *const y = s.y.data(), *const z = s.z.data();
  const double lx = box_.lx, ly = box_.ly;

  // Appends the partners j > i of i within reach + skin to `out`, in a fixed order: cells by
  // x, y, z offset, members of a cell by slot (the counting sort is stable). Cells adjacent
  // along z are adjacent in `members`, so each (x, y) column of neighbour cells is one run of
  // members (z is open: no wrap), scanned without a branch: every candidate is written, and
  // kept when it is a partner. After a re-ordering along space (`in_cell_order`, the usual
  // case) member p is slot p, and each run starts past i.
  const bool in_cell_order = in_sorted_order || std::is_sorted(members.begin(), members.end());
#if defined(__x86_64__)
  const bool avx512 = cpu_has_avx512();
#endif
  auto append_partners = [&](std::uint32_t i, std::vector<std::uint32_t>& out) {
    int cx, cy, cz;
    g.cell_of(x[i], y[i], z[i], cx, cy, cz);
    int ox[3], oy[3];
    const int nx = neighbour_cells(cx, g.ncx, ox), ny = neighbour_cells(cy, g.ncy, oy);
    const int z_first = std::max(0, cz - 1), z_last = std::min(g.ncz - 1, cz + 1);
    const std::uint32_t* const past_i = members.data() + i + 1;
    const std::uint32_t* run_lo[9];
    const std::uint32_t* run_hi[9];
    std::size_t candidates = 0;
    int scans = 0;
    for (int a = 0; a < nx; ++a)
      for (int b = 0; b < ny; ++b) {
        const std::uint32_t* lo = members.data() + start[g.index(ox[a], oy[b], z_first)];
        const std::uint32_t* const hi = members.data() + start[g.index(ox[a], oy[b], z_last) + 1];
        if (in_cell_order) lo = std::max(lo, past_i);
        if (lo >= hi) continue;
        run_lo[scans] = lo, run_hi[scans] = hi, ++scans;
        candidates += std::size_t(hi - lo);
      }
    const double xi = x[i], yi = y[i], zi = z[i];
    std::size_t kept = out.size();
    out.resize(kept + candidates);
    std::uint32_t* const row = out.data();
    for (int m = 0; m < scans; ++m) {
#if defined(__x86_64__)
      if (in_cell_order && avx512) {  // member p is slot p: each run is a range of slots
        kept += scan_slots_avx512(std::uint32_t(run_lo[m] - members.data()),
                                  std::uint32_t(run_hi[m] - members.data()), xi, yi, zi, x, y, z,
                                  lx, ly, rc2, row + kept);
        continue;
      }
#endif
      for (const std::uint32_t* p = run_lo[m]; p != run_hi[m]; ++p) {
        const std::uint32_t j = *p;
        const double dx = PeriodicBox::wrap_delta(x[j] - xi, lx);
        const double dy = PeriodicBox::wrap_delta(y[j] - yi, ly);
        const double dz = z[j] - zi;
        row[kept] = j;
        kept += (j > i) & (dx * dx + dy * dy + dz * dz < rc2);  // half list: the lower slot owns it
      }
    }
    out.resize(kept);
  };

  const std::size_t nblocks = (n + kSumBlock - 1) / kSumBlock;
  std::vector<std::vector<std::uint32_t>> rows(nblocks);
  offset_.assign(n + 1, 0);
  const bool parallel = n >= kParallelMin;
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    std::vector<std::uint32_t>& out = rows[b];
    out.reserve(8 * kSumBlock);
    for (std::size_t i = b * kSumBlock; i < std::min(n, (b + 1) * kSumBlock); ++i) {
      const std::size_t before = out.size();
      append_partners(std::uint32_t(i), out);
      offset_[i + 1] = std::uint32_t(out.size() - before);
    }
  });
  for (std::size_t i = 0; i < n; ++i) offset_[i + 1] += offset_[i];
  list_.resize(offset_[n]);
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    std::copy(rows[b].begin(), rows[b].end(), list_.begin() + offset_[b * kSumBlock]);
  });
}

void NeighbourList::build(const State& s, const std::vector<std::uint32_t>* order) {
  const std::size_t n = s.size();
  std::vector<std::uint32_t> old_offset, old_list, old_entry_slot;
  std::vector<std::uint64_t> old_state;
  old_offset.swap(offset_);
  old_list.swap(list_);
  old_entry_slot.swap(entry_slot_);
  old_state.swap(slot_state_);
  build_rows(s, order != nullptr && sorted_);
  sorted_ = false;
  build_transposed();

  // Carry the contact state of every pair that was already listed.
  if (!old_state.empty()) {
    parallel_for(n, n >= kParallelMin, [&](std::size_t i) {
      const std::uint32_t oi = order ? (*order)[i] : std::uint32_t(i);  // slots at the last build
      for (std::size_t e = offset_[i]; e < offset_[i + 1]; ++e) {
        const std::uint32_t oj = order ? (*order)[list_[e]] : list_[e];
        const std::uint32_t lo = std::min(oi, oj), hi = std::max(oi, oj);  // where it was listed
        for (std::size_t m = old_offset[lo]; m < old_offset[lo + 1]; ++m)
          if (old_list[m] == hi) {
            slot_state_[entry_slot_[e]] = old_state[old_entry_slot[m]];
            break;
          }
      }
    });
  }
  ref_x_ = s.x, ref_y_ = s.y, ref_z_ = s.z;
  ++builds_;
}

void NeighbourList::build_transposed() {
  const std::size_t n = particles_ = offset_.empty() ? 0 : offset_.size() - 1;
  const std::size_t groups = (n + kLanes - 1) / kLanes, nblocks = (n + kSumBlock - 1) / kSumBlock;
  const bool parallel = n >= kParallelMin;
  // Per block, its particles by decreasing row length, ties by slot (a counting sort), and the
  // columns of each group: the length of its first, longest, row.
  member_.resize(kLanes * groups);
  column_first_.assign(groups + 1, 0);
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    std::uint32_t longest = 0;
    for (std::size_t i = begin; i < end; ++i) longest = std::max(longest, count(i));
    std::vector<std::uint32_t> at(longest + 2, 0);  // by longest - length: decreasing length
    for (std::size_t i = begin; i < end; ++i) ++at[longest - count(i) + 1];
    for (std::uint32_t k = 0; k <= longest; ++k) at[k + 1] += at[k];
    for (std::size_t i = begin; i < end; ++i) member_[begin + at[longest - count(i)]++] = i;
    for (std::size_t g = begin / kLanes; g < (end + kLanes - 1) / kLanes; ++g) {
      for (std::size_t l = live_lanes(g); l < kLanes; ++l)
        member_[kLanes * g + l] = member_[kLanes * g];
      column_first_[g + 1] = count(member_[kLanes * g]);
    }
  });
  for (std::size_t g = 0; g < groups; ++g) column_first_[g + 1] += column_first_[g];
  // The columns, and the first slot of each row.
  slot_partner_.resize(kLanes * std::size_t(column_first_[groups]));
  first_slot_.resize(n);
  entry_slot_.resize(list_.size());
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    for (std::size_t g = begin / kLanes; g < (end + kLanes - 1) / kLanes; ++g) {
      const std::size_t live = live_lanes(g);
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t i = member_[kLanes * g + l];
        const std::uint32_t length = l < live ? count(i) : 0;
        if (l < live) first_slot_[i] = std::uint32_t(kLanes * column_first_[g] + l);
        for (std::uint32_t c = 0; c < column_first_[g + 1] - column_first_[g]; ++c) {
          const std::size_t k = kLanes * (column_first_[g] + c) + l;
          slot_partner_[k] = c < length ? list_[offset_[i] + c] : i;
          if (c < length) entry_slot_[offset_[i] + c] = std::uint32_t(k);
        }
      }
    }
  });
  slot_state_.assign(slot_partner_.size(), kSeparated);
  // The slots naming each particle, in increasing entry order, in groups padded with the
  // padding slot; the blocks each block's forces need, from the owners of those entries (the
  // rows in increasing order: each block's list comes out sorted).
  const std::size_t forced = forced_group();
  const std::size_t group = named_group_ = forced                                      ? forced
                                           : list_.size() >= n && list_.size() < 3 * n ? 4
                                                                                       : 2;
  std::vector<std::uint32_t> named_count(n, 0);
  for (std::uint32_t j : list_) ++named_count[j];
  named_offset_.assign(n + 1, 0);
  for (std::size_t j = 0; j < n; ++j)
    named_offset_[j + 1] =
        std::uint32_t(named_offset_[j] + (named_count[j] + group - 1) / group * group);
  named_.assign(named_offset_[n], padding_slot());
  std::vector<std::uint32_t> fill(named_offset_.begin(), named_offset_.end() - 1);
  std::vector<std::vector<std::uint32_t>> needs(nblocks);
  for (std::size_t b = 0; b < nblocks; ++b) needs[b].push_back(std::uint32_t(b));
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t owner_block = std::uint32_t(i / kSumBlock);
    for (std::size_t e = offset_[i]; e < offset_[i + 1]; ++e) {
      const std::uint32_t j = list_[e];
      named_[fill[j]++] = entry_slot_[e];  // increasing e
      std::vector<std::uint32_t>& blocks = needs[j / kSumBlock];
      if (blocks.back() != owner_block) blocks.push_back(owner_block);
    }
  }
  needed_offset_.assign(nblocks + 1, 0);
  needed_.clear();
  for (std::size_t b = 0; b < nblocks; ++b) {
    std::vector<std::uint32_t>& blocks = needs[b];
    std::sort(blocks.begin(), blocks.end());
    blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
    needed_.insert(needed_.end(), blocks.begin(), blocks.end());
    needed_offset_[b + 1] = std::uint32_t(needed_.size());
  }
}

std::vector<std::uint8_t> NeighbourList::contact_states() const {
  std::vector<std::uint8_t> states(list_.size());
  for (std::size_t e = 0; e < list_.size(); ++e)
    states[e] = std::uint8_t(slot_state_[entry_slot_[e]]);
  return states;
}

void NeighbourList::restore(const State& reference, const std::vector<std::uint8_t>& contact_states,
                            long builds) {
  build_rows(reference, false);
  build_transposed();
  for (std::size_t e = 0; e < std::min(list_.size(), contact_states.size()); ++e)
    slot_state_[entry_slot_[e]] = contact_states[e];
  ref_x_ = reference.x, ref_y_ = reference.y, ref_z_ = reference.z;
  builds_ = builds;
}

}  // namespace vdwgran
