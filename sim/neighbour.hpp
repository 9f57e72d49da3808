// Cell list plus Verlet list with a skin (O(N)), periodic in x and y, open in z.
// Full list: every pair appears in the lists of both partners, each list in a fixed order
// (cells visited in a fixed order, particles by index), so each particle's force is summed
// in the same order whatever the thread count.
#pragma once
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
};

class NeighbourList {
 public:
  NeighbourList(PeriodicBox box, double reach, double skin) : box_(box), reach_(reach), skin_(skin) {}

  // Rebuilds from the current positions and makes them the reference for `needs_rebuild`.
  // Per-entry contact flags survive a rebuild for the pairs that stay in the list.
  void build(const State& s);
  // True when some particle has moved more than half the skin since the last build.
  double max_displacement_sq(const State& s) const;
  bool needs_rebuild(const State& s) const { return max_displacement_sq(s) > 0.25 * skin_ * skin_; }

  std::uint32_t count(std::size_t i) const { return count_[i]; }
  const std::uint32_t* neighbours(std::size_t i) const { return &list_[i * stride_]; }
  std::uint8_t* touching(std::size_t i) { return &touching_[i * stride_]; }
  const std::uint8_t* touching(std::size_t i) const { return &touching_[i * stride_]; }
  long builds() const { return builds_; }
  double cutoff() const { return reach_ + skin_; }
  const PeriodicBox& box() const { return box_; }

  // Reference positions of the last build (a checkpoint stores them: the list is a function
  // of them, and the summation order is a function of the list).
  const std::vector<double>& reference_x() const { return ref_x_; }
  const std::vector<double>& reference_y() const { return ref_y_; }
  const std::vector<double>& reference_z() const { return ref_z_; }
  const std::vector<std::uint8_t>& touching_flags() const { return touching_; }
  // Restores a list from saved reference positions and flags (resume).
  void restore(const State& reference, const std::vector<std::uint8_t>& flags, long builds);

 private:
  void build_lists(const State& s, std::vector<std::uint32_t>& list, std::vector<std::uint32_t>& count,
                   std::size_t& stride) const;

  PeriodicBox box_;
  double reach_, skin_;
  std::size_t stride_ = 0;
  std::vector<std::uint32_t> list_, count_;
  std::vector<std::uint8_t> touching_;
  std::vector<double> ref_x_, ref_y_, ref_z_;
  long builds_ = 0;
};

}  // namespace vdwgran
