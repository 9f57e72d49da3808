// The cell list finds exactly the pairs an O(N^2) search finds, periodic images included.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "analysis/neighbors.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

std::set<std::pair<int, int>> brute_force(const Box& box, const Positions& p, double cutoff) {
  std::set<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const Vec3 d = box.minimum_image(p[j] - p[i]);
      if (dot(d, d) < cutoff * cutoff) pairs.insert({int(i), int(j)});
    }
  }
  return pairs;
}

void expect_same_as_brute_force(const Box& box, const Positions& p, double cutoff, int reach = 0,
                                int shifts = -1) {
  const CellList cells(box, p, cutoff);
  if (reach > 0) {
    EXPECT_EQ(cells.reach(), reach);
  }
  if (shifts >= 0) {
    EXPECT_EQ(cells.uses_shifts(), bool(shifts));
  }
  const std::vector<Pair> found = find_pairs(box, p, cutoff);
  std::set<std::pair<int, int>> got;
  for (const Pair& b : found) {
    ASSERT_LT(b.i, b.j);
    EXPECT_TRUE(got.insert({b.i, b.j}).second) << "pair reported twice";
    const Vec3 d = box.minimum_image(p[b.j] - p[b.i]);
    EXPECT_NEAR(b.separation.x, d.x, 1e-12);
    EXPECT_NEAR(b.separation.y, d.y, 1e-12);
    EXPECT_NEAR(b.separation.z, d.z, 1e-12);
    EXPECT_NEAR(b.distance, norm(d), 1e-12);
  }
  EXPECT_EQ(got, brute_force(box, p, cutoff));
}

TEST(Neighbours, SlabBoxEqualsBruteForce) {
  std::mt19937_64 rng(11);
  Box box;
  box.length = {12.0, 7.0, 6.0};
  box.periodic = {true, true, false};
  // Points pushed against every face so that periodic images matter.
  Positions p = test::uniform_points(rng, 1500, 0.0, 12.0, 7.0, 0.0, 6.0);
  for (int k = 0; k < 50; ++k) p.push_back({11.99 - 0.001 * k, 0.005 * k, 3.0});
  expect_same_as_brute_force(box, p, 1.01, 1, 1);  // 3-cell stencil, periodic shifts
  expect_same_as_brute_force(box, p, 1.8);
  expect_same_as_brute_force(box, p, 3.4, 1, 0);  // 2 cells along y: minimum image
}

TEST(Neighbours, HalfSizeCellsWithFiveCellStencil) {
  std::mt19937_64 rng(14);
  Box box;
  box.length = {20.0, 20.0, 6.0};
  box.periodic = {true, true, false};
  const Positions p = test::uniform_points(rng, 6000, 0.0, 20.0, 20.0, 0.0, 6.0);
  expect_same_as_brute_force(box, p, 2.5, 2, 1);
}

TEST(Neighbours, FewCellsPerPeriodicDirection) {
  // 2 and 1 cells along periodic directions: offsets -1 and +1 reach the same cell.
  std::mt19937_64 rng(12);
  Box box;
  box.length = {2.5, 3.9, 5.0};
  box.periodic = {true, true, true};
  const Positions p = test::uniform_points(rng, 400, 0.0, 2.5, 3.9, 0.0, 5.0);
  for (double cutoff : {1.01, 1.24}) expect_same_as_brute_force(box, p, cutoff, 1, 0);
}

TEST(Neighbours, OpenBoxAndOutOfSlabPoints) {
  std::mt19937_64 rng(13);
  Box box;
  box.length = {10.0, 10.0, 4.0};
  box.periodic = {false, false, false};
  Positions p = test::uniform_points(rng, 800, -1.0, 11.0, 10.0, -0.3, 4.3);
  expect_same_as_brute_force(box, p, 1.5);
}

TEST(Neighbours, CutoffAboveHalfPeriodicLengthIsRejected) {
  Box box;
  box.length = {4.0, 4.0, 4.0};
  const Positions p = {{1, 1, 1}, {2, 2, 2}};
  EXPECT_THROW(find_pairs(box, p, 2.01), std::invalid_argument);
}

}  // namespace
}  // namespace vdwgran::analysis
