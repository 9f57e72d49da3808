// Cell list plus Verlet list with a skin (O(N)), periodic in x and y, open in z.
// Half list in compressed rows: pair (i, j) is listed once, under i < j, in a fixed order
// (cells visited in a fixed order, particles by slot); entry e in [first(i), first(i+1))
// names a partner of i. The rows are the canonical list (its contact states are kept per row
// entry by checkpoints); the force loop runs on a transposed copy of them (below), with, for
// each j, the slots that name it in increasing entry order. A force summed over "own entries,
// then the entries naming it" is thus summed in the same order whatever the thread count.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/lanes.hpp"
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
  // R: double, or the lanes of a vector (lanes.hpp).
  template <class R>
  static R wrap_delta_select(R d, double l) {
    const R side = splat<R>(l);
    return (d - (d > splat<R>(0.5 * l) ? side : splat<R>(0.0))) +
           (d < splat<R>(-0.5 * l) ? side : splat<R>(-0.0));
  }
};

class NeighbourList {
 public:
  NeighbourList(PeriodicBox box, double reach, double skin)
      : box_(box), reach_(reach), skin_(skin) {}

  // The storage order that walks the cells (x, then y, then z) with particles by slot within a
  // cell: new slot i takes old slot order[i]. Neighbours then sit close in memory, and a run
  // of consecutive slots is a slab across x, whose faces (Ly x Lz, the box's smallest cross
  // section) are all that the threads' runs of blocks share. The cells are kept for the build
  // that follows.
  std::vector<std::uint32_t> spatial_order(const State& s);
  // Rebuilds from the current positions and makes them the reference positions (kept by
  // checkpoints; the step measures each particle's move since them).
  // Per-entry contact states survive a rebuild for the pairs that stay in the list; when the
  // state was re-ordered since the last build, `order` maps the slots: it must be what
  // spatial_order just returned, with `s` re-ordered by it (the build then takes the cells
  // from that sort instead of sorting again).
  void build(const State& s, const std::vector<std::uint32_t>* order = nullptr);

  // The entries of i: [first(i), first(i + 1)).
  std::size_t first(std::size_t i) const { return offset_[i]; }
  std::uint32_t count(std::size_t i) const { return offset_[i + 1] - offset_[i]; }
  std::uint32_t partner(std::size_t e) const { return list_[e]; }
  std::size_t entries() const { return list_.size(); }
  // The raw rows, for the hot loops (pointers held in locals cannot be aliased by stores).
  const std::uint32_t* offsets() const { return offset_.data(); }
  const std::uint32_t* partners() const { return list_.data(); }
  // The transposed copy of the list, built with it, on which the force loop runs: a lane of a
  // vector per particle, each adding its own row in list order (the order of the rows' sums),
  // with its own coordinates loaded once and its partners' from contiguous columns. Within
  // each block of kSumBlock slots the particles are taken by decreasing row length (ties by
  // slot) in groups of kLanes: members()[kLanes g + l] is the particle of lane l of group g
  // (past the last particle, the group's first again: a lane without a row, live_lanes(g)
  // tells). Sorted, the rows of a group are alike in length, so few slots are dummies (3.5%
  // in the coexistence bench state, 43% in slot order). Group g has columns [column_firsts()[g],
  // column_firsts()[g + 1]), as many as its longest row; slot kLanes c + l of column c names
  // the c-th partner of lane l's particle, in row order, or, past its row's end, the particle
  // itself: a dummy, which the force loop takes as out of range (a real entry never names its
  // own particle). Group g lies in block g / kGroupsPerBlock, so its slots are written by the
  // block that owns their entries, as with the rows. Entry e of row i is slot
  // slot_of_entry(i, e) = first_slots()[i] + kLanes (e - first(i)). For the partner's share,
  // [named_offsets()[j], named_offsets()[j + 1]) in named_slots() are the slots naming j in
  // increasing entry order, then copies of padding_slot() up to a multiple of
  // named_group(): "own slots in row order, then the slots naming i" is the order of the
  // force sums whatever the layout and the thread count.
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kGroupsPerBlock = kSumBlock / kLanes;
  static_assert(kSumBlock % kLanes == 0, "a group of lanes lies within one block");
  std::size_t slots() const { return slot_partner_.size(); }
  std::size_t groups() const { return column_first_.size() - 1; }
  std::size_t live_lanes(std::size_t g) const { return std::min(kLanes, particles_ - kLanes * g); }
  // Members and partners are 64-bit, as wide as the doubles they index: the force loop loads
  // and compares them in vectors of the same width as its doubles' (lanes.hpp).
  const std::uint64_t* members() const { return member_.data(); }
  const std::uint32_t* column_firsts() const { return column_first_.data(); }
  const std::uint64_t* slot_partners() const { return slot_partner_.data(); }
  const std::uint32_t* first_slots() const { return first_slot_.data(); }
  std::size_t slot_of_entry(std::size_t i, std::size_t e) const {
    return first_slot_[i] + kLanes * (e - offset_[i]);
  }
  // The same for every entry at once, for loops over entries in order.
  const std::uint32_t* entry_slots() const { return entry_slot_.data(); }
  // The named slots in groups of fixed length (a particle is named by 0 to 7 entries at
  // random, and a loop that ends at a random count mispredicts its exit every time), padded
  // with padding_slot(), one past the last slot, where per-slot force arrays hold +0.0 (x -
  // (+0.0) is x for every x). The group is 4 where the mean number m of entries naming a
  // particle (m = entries / particles) is in [1, 3), else 2: where particles are named a few
  // times, a group that most of them fill in one pass; elsewhere, little padding (chosen on
  // the bench scenes, bench/LAYOUT.md).
  std::size_t named_group() const { return named_group_; }
  // Forces the group of every list built from now on (1, 2 or 4; 0: by m as above), for tests
  // and benchmarks: every group gives the same bits. Process-wide.
  static void force_named_group(std::size_t group);
  std::uint32_t padding_slot() const { return std::uint32_t(slot_partner_.size()); }
  const std::uint32_t* named_offsets() const { return named_offset_.data(); }
  const std::uint32_t* named_slots() const { return named_.data(); }
  // Each slot's ContactState (see contact_states), which the force loop updates; dummy slots
  // stay separated. 64-bit, as the indices, for the same reason.
  std::uint64_t* slot_states() { return slot_state_.data(); }
  const std::uint64_t* slot_states() const { return slot_state_.data(); }
  // The blocks (of kSumBlock slots) whose pairs the forces on block b need, in increasing
  // order: b itself and every block that owns an entry naming a particle of b (all <= b: an
  // entry's owner is its lower slot). The forces on b are complete once their pairs are.
  const std::uint32_t* needed_blocks_begin(std::size_t b) const {
    return needed_.data() + needed_offset_[b];
  }
  const std::uint32_t* needed_blocks_end(std::size_t b) const {
    return needed_.data() + needed_offset_[b + 1];
  }
  std::size_t first_owner_block(std::size_t b) const { return needed_[needed_offset_[b]]; }
  // Each listed pair's ContactState after the last force evaluation (separated, touching, or
  // near: touched and not yet past the gap), per row entry, for the collision counts; carried
  // over by `build` for the pairs that stay listed (a pair leaves the list only beyond reach +
  // skin, past the gap), kept by checkpoints. Read from the slots.
  std::vector<std::uint8_t> contact_states() const;

  long builds() const { return builds_; }
  double cutoff() const { return reach_ + skin_; }
  const PeriodicBox& box() const { return box_; }

  // Reference positions of the last build (a checkpoint stores them: the list is a function
  // of them, and the summation order is a function of the list).
  const std::vector<double>& reference_x() const { return ref_x_; }
  const std::vector<double>& reference_y() const { return ref_y_; }
  const std::vector<double>& reference_z() const { return ref_z_; }
  // Restores a list from saved reference positions and contact states (resume).
  void restore(const State& reference, const std::vector<std::uint8_t>& contact_states,
               long builds);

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
  // The transposed copy, the named slots and the blocks needed, from the rows; every slot
  // separated.
  void build_transposed();

  PeriodicBox box_;
  double reach_, skin_;
  std::vector<std::uint32_t> offset_, list_;
  std::vector<std::uint64_t> member_, slot_partner_;
  std::vector<std::uint32_t> column_first_, first_slot_, entry_slot_;
  std::vector<std::uint32_t> named_offset_, named_;
  std::size_t named_group_ = 4, particles_ = 0;
  std::vector<std::uint32_t> needed_offset_, needed_;
  std::vector<std::uint64_t> slot_state_;
  std::vector<double> ref_x_, ref_y_, ref_z_;
  long builds_ = 0;
  // The cells of the last spatial_order (its grid and each cell's first position), until the
  // build that follows it.
  Grid sorted_grid_;
  std::vector<std::uint32_t> sorted_start_;
  bool sorted_ = false;
};

}  // namespace vdwgran
