// The Verlet list against a brute-force O(N^2) search, periodic images included.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "sim/neighbour.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// The partners j > i of slot i within rc (the half list's convention).
std::set<std::uint32_t> brute_force(const State& s, std::size_t i, const PeriodicBox& box, double rc) {
  std::set<std::uint32_t> out;
  for (std::size_t j = i + 1; j < s.size(); ++j) {
    // All 9 periodic images in x and y, not the minimum-image shortcut.
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        double dx = s.x[j] + a * box.lx - s.x[i], dy = s.y[j] + b * box.ly - s.y[i], dz = s.z[j] - s.z[i];
        if (dx * dx + dy * dy + dz * dz < rc * rc) out.insert(std::uint32_t(j));
      }
  }
  return out;
}

TEST(Neighbour, EqualsBruteForceAfterManyStepsAndRebuilds) {
  // A small dense box so that many pairs cross the periodic sides.
  Scene sc = test::scene("[particles]\nfilling_fraction = 0.25\n[box]\nsize_d = [8.0, 7.0, 6.0]\n"
                         "[drive]\namplitude_d = 0.5\n[init]\nspeed = 0.05\n");
  Simulation sim(sc);
  const PeriodicBox box{sim.derived().box[0], sim.derived().box[1]};
  const double reach = sim.derived().reach;
  int checks = 0;
  for (int k = 1; k <= 3000; ++k) {
    sim.step(false);
    if (k % 250) continue;
    const State& s = sim.state();
    // (1) A fresh build holds exactly the pairs within reach + skin.
    NeighbourList fresh(box, reach, sc.skin_d * sc.diameter);
    fresh.build(s);
    for (std::size_t i = 0; i < s.size(); ++i) {
      std::set<std::uint32_t> listed;
      for (std::size_t e = fresh.first(i); e < fresh.first(i + 1); ++e) listed.insert(fresh.partner(e));
      ASSERT_EQ(listed.size(), fresh.count(i)) << "duplicate entries for particle " << i;
      ASSERT_EQ(listed, brute_force(s, i, box, fresh.cutoff())) << "particle " << i << " at step " << k;
    }
    // (1b) The same after a re-ordering along space, as a rebuild does: the scan then runs
    // over ranges of slots (eight at a time where the CPU has AVX-512), and each row is in
    // increasing slot order.
    State sorted = s;
    NeighbourList ordered(box, reach, sc.skin_d * sc.diameter);
    const std::vector<std::uint32_t> order = ordered.spatial_order(sorted);
    sorted.permute(order);
    ordered.build(sorted, &order);
    for (std::size_t i = 0; i < sorted.size(); ++i) {
      const std::vector<std::uint32_t> row(ordered.partners() + ordered.first(i), ordered.partners() + ordered.first(i + 1));
      ASSERT_TRUE(std::is_sorted(row.begin(), row.end())) << "row of slot " << i;
      ASSERT_EQ(std::set<std::uint32_t>(row.begin(), row.end()), brute_force(sorted, i, box, ordered.cutoff()))
          << "slot " << i << " at step " << k << ", re-ordered";
    }
    // (2) The running list, built steps ago, still holds every pair within reach.
    const NeighbourList& running = sim.neighbours();
    for (std::size_t i = 0; i < s.size(); ++i) {
      std::set<std::uint32_t> listed;
      for (std::size_t e = running.first(i); e < running.first(i + 1); ++e) listed.insert(running.partner(e));
      for (std::uint32_t j : brute_force(s, i, box, reach)) ASSERT_TRUE(listed.count(j)) << i << "-" << j;
    }
    // (3) The reverse index names, for each j, exactly the entries (i, k) with partner j.
    std::vector<std::set<std::uint32_t>> named(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      for (std::size_t e = running.first(i); e < running.first(i + 1); ++e)
        named[running.partner(e)].insert(std::uint32_t(e));
    for (std::size_t j = 0; j < s.size(); ++j) {
      std::set<std::uint32_t> rev(running.reverse_begin(j), running.reverse_end(j));
      ASSERT_EQ(rev, named[j]) << "reverse index of " << j;
    }
    ++checks;
  }
  EXPECT_EQ(checks, 12);
  EXPECT_GT(sim.neighbours().builds(), 20) << "the test must cross many rebuilds";
}

// A box long in x, several blocks of slots: storage runs along x first (the x cell never
// decreases with the slot), and each block lists exactly the blocks whose entries name its
// particles, itself included; the last block needs the first (pairs across the periodic ends).
TEST(Neighbour, BlocksNeededAreTheOwnersOfTheEntriesNamingTheirParticles) {
  Scene sc = test::scene("[particles]\nfilling_fraction = 0.3\n[box]\nsize_d = [40.0, 6.0, 6.0]\n"
                         "[drive]\namplitude_d = 0.5\n[init]\nspeed = 0.05\n");
  Simulation sim(sc);
  for (int k = 0; k < 200; ++k) sim.step(false);
  const State& s = sim.state();
  const NeighbourList& list = sim.neighbours();
  const std::size_t n = s.size(), nblocks = (n + kSumBlock - 1) / kSumBlock;
  ASSERT_GE(nblocks, 3u);
  // The reference positions are those of the last build, whose storage order it made.
  const double lx = sim.derived().box[0];
  const int ncx = std::max(1, int(lx / list.cutoff()));
  const auto x_cell = [&](std::size_t i) { return std::min(ncx - 1, int(list.reference_x()[i] * (ncx / lx))); };
  for (std::size_t i = 1; i < n; ++i) ASSERT_LE(x_cell(i - 1), x_cell(i)) << "slot " << i;
  std::vector<std::set<std::uint32_t>> needs(nblocks);
  for (std::size_t b = 0; b < nblocks; ++b) needs[b].insert(std::uint32_t(b));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = list.first(i); e < list.first(i + 1); ++e)
      needs[list.partner(e) / kSumBlock].insert(std::uint32_t(i / kSumBlock));
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::vector<std::uint32_t> listed(list.needed_blocks_begin(b), list.needed_blocks_end(b));
    EXPECT_EQ(listed, std::vector<std::uint32_t>(needs[b].begin(), needs[b].end())) << "block " << b;
    EXPECT_EQ(list.first_owner_block(b), *needs[b].begin());
  }
  EXPECT_TRUE(needs[nblocks - 1].count(0)) << "the last block needs the first across x's periodic ends";
}

}  // namespace
}  // namespace vdwgran
