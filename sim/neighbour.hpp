// Cell list plus Verlet list with a skin (O(N)), periodic in x and y, open in z.
// Half list in compressed rows: pair (i, j) is listed once, under i < j, in a fixed order
// (cells visited in a fixed order, particles by slot); entry e in [first(i), first(i+1))
// names a partner of i. The reverse index lists, for each j, the entries that name it, in
// increasing order. A force summed over "own entries, then reverse entries" is thus summed
// in the same order whatever the thread count.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/state.hpp"

namespace vdwgran {

struct PeriodicBox {
  double lx, ly;
  // Minimum-image difference b - a along a periodic side (|b - a| < 1.5 L assumed).
  static double wrap_delta(double d, double l) {
    if (d > 0.5 * l) return d - l;
    if (d < -0.5 * l) return d + l;
    return d;
  }
  // The same bits without a branch, for vectorised loops: d - (+0.0) and x + (-0.0) are x.
  static double wrap_delta_select(double d, double l) {
    return (d - (d > 0.5 * l ? l : 0.0)) + (d < -0.5 * l ? l : -0.0);
  }
};

class NeighbourList {
 public:
  NeighbourList(PeriodicBox box, double reach, double skin) : box_(box), reach_(reach), skin_(skin) {}

  // The storage order that walks the cells (x, then y, then z) with particles by slot within a
  // cell: new slot i takes old slot order[i]. Neighbours then sit close in memory, and a run
  // of consecutive slots is a slab across x, whose faces (Ly x Lz, the box's smallest cross
  // section) are all that the threads' runs of blocks share. The cells are kept for the build
  // that follows.
  std::vector<std::uint32_t> spatial_order(const State& s);
  // Rebuilds from the current positions and makes them the reference for `needs_rebuild`.
  // Per-entry contact states survive a rebuild for the pairs that stay in the list; when the
  // state was re-ordered since the last build, `order` maps the slots: it must be what
  // spatial_order just returned, with `s` re-ordered by it (the build then takes the cells
  // from that sort instead of sorting again).
  void build(const State& s, const std::vector<std::uint32_t>* order = nullptr);
  // True when some particle has moved more than half the skin since the last build.
  double max_displacement_sq(const State& s) const;
  bool needs_rebuild(const State& s) const { return max_displacement_sq(s) > 0.25 * skin_ * skin_; }

  std::size_t first(std::size_t i) const { return offset_[i]; }  // entries of i: [first(i), first(i+1))
  std::uint32_t count(std::size_t i) const { return offset_[i + 1] - offset_[i]; }
  std::uint32_t partner(std::size_t e) const { return list_[e]; }
  std::size_t entries() const { return list_.size(); }
  // The raw rows, for the hot loops (pointers held in locals cannot be aliased by stores).
  const std::uint32_t* offsets() const { return offset_.data(); }
  const std::uint32_t* partners() const { return list_.data(); }
  // Every entry that concerns i, in force-summation order: its own entries (i is the lower
  // slot), then the reverse ones (i is the partner) with kReverse set, then copies of
  // padding_entry() up to a multiple of incidence_group(): [incidence_offsets()[i],
  // incidence_offsets()[i + 1]) in incidences(). One loop per particle instead of two, in
  // groups of fixed length (a gas particle has 0 to 7 at random, and a loop that ends at a
  // random count mispredicts its exit every time), chosen by the mean number m of incidences
  // per particle: 1 for m < 2 (a dilute gas, where a group would be mostly padding), 2 for
  // m < 6, else 4 (measured on the bench scenes: m = 1.4, 3.1 and 9.4).
  static constexpr std::uint32_t kReverse = 0x80000000u;
  std::size_t incidence_group() const { return incidence_group_; }
  // Forces the group of every list built from now on (1, 2 or 4; 0: by m as above), for tests
  // and benchmarks: every group gives the same bits. Process-wide.
  static void force_incidence_group(std::size_t group);
  // The entry index one past the last: per-entry arrays hold a neutral element there.
  std::uint32_t padding_entry() const { return std::uint32_t(list_.size()); }
  const std::uint32_t* incidence_offsets() const { return incidence_offset_.data(); }
  const std::uint32_t* incidences() const { return incidence_.data(); }
  // The lower slot i of each entry (the row it sits in), for loops over entries.
  const std::uint32_t* owners() const { return owner_.data(); }
  // The entries whose partner is j, for j's share of the pair forces.
  const std::uint32_t* reverse_begin(std::size_t j) const { return reverse_.data() + reverse_offset_[j]; }
  const std::uint32_t* reverse_end(std::size_t j) const { return reverse_.data() + reverse_offset_[j + 1]; }
  // The blocks (of kSumBlock slots) whose pairs the forces on block b need, in increasing
  // order: b itself and every block that owns an entry naming a particle of b (all <= b: an
  // entry's owner is its lower slot). The forces on b are complete once their pairs are.
  const std::uint32_t* needed_blocks_begin(std::size_t b) const { return needed_.data() + needed_offset_[b]; }
  const std::uint32_t* needed_blocks_end(std::size_t b) const { return needed_.data() + needed_offset_[b + 1]; }
  std::size_t first_owner_block(std::size_t b) const { return needed_[needed_offset_[b]]; }
  // Each listed pair's ContactState after the last force evaluation (separated, touching, or
  // near: touched and not yet past the gap), for the collision counts; carried over by
  // `build` for the pairs that stay listed (a pair leaves the list only beyond reach + skin,
  // past the gap), kept by checkpoints.
  std::vector<std::uint8_t>& contact_states() { return touching_; }
  const std::vector<std::uint8_t>& contact_states() const { return touching_; }

  long builds() const { return builds_; }
  double cutoff() const { return reach_ + skin_; }
  const PeriodicBox& box() const { return box_; }

  // Reference positions of the last build (a checkpoint stores them: the list is a function
  // of them, and the summation order is a function of the list).
  const std::vector<double>& reference_x() const { return ref_x_; }
  const std::vector<double>& reference_y() const { return ref_y_; }
  const std::vector<double>& reference_z() const { return ref_z_; }
  // Restores a list from saved reference positions and contact states (resume).
  void restore(const State& reference, const std::vector<std::uint8_t>& contact_states, long builds);

  // Cells of side >= reach + skin over x in [0, Lx), y in [0, Ly), z over the particles' span.
  struct Grid {
    int ncx = 1, ncy = 1, ncz = 1;
    double sx = 0, sy = 0, sz = 0, zmin = 0;
    std::size_t cells() const { return std::size_t(ncx) * ncy * ncz; }
    void cell_of(double x, double y, double z, int& cx, int& cy, int& cz) const {
      cx = std::min(ncx - 1, int(x * sx));
      cy = std::min(ncy - 1, int(y * sy));
      cz = std::min(ncz - 1, int((z - zmin) * sz));
    }
    std::uint32_t index(int cx, int cy, int cz) const {
      return std::uint32_t((std::size_t(cx) * ncy + cy) * ncz + cz);
    }
  };

 private:
  Grid grid(const State& s) const;
  // `in_sorted_order`: s is in the order of the last spatial_order, whose cells it uses.
  void build_rows(const State& s, bool in_sorted_order);
  void build_reverse();

  PeriodicBox box_;
  double reach_, skin_;
  std::vector<std::uint32_t> offset_, list_;
  std::vector<std::uint32_t> reverse_offset_, reverse_, owner_;
  std::vector<std::uint32_t> incidence_offset_, incidence_;
  std::size_t incidence_group_ = 4;
  std::vector<std::uint32_t> needed_offset_, needed_;
  std::vector<std::uint8_t> touching_;
  std::vector<double> ref_x_, ref_y_, ref_z_;
  long builds_ = 0;
  // The cells of the last spatial_order (its grid and each cell's first position), until the
  // build that follows it.
  Grid sorted_grid_;
  std::vector<std::uint32_t> sorted_start_;
  bool sorted_ = false;
};

}  // namespace vdwgran
