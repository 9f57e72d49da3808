// The Verlet list against a brute-force O(N^2) search, periodic images included.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "sim/neighbour.hpp"
#include "test_helpers.hpp"

namespace vdwgran {
namespace {

// The partners j > i of slot i within rc (the half list's convention).
std::set<std::uint32_t> brute_force(const State& s, std::size_t i, const PeriodicBox& box,
                                    double rc) {
  std::set<std::uint32_t> out;
  for (std::size_t j = i + 1; j < s.size(); ++j) {
    // All 9 periodic images in x and y, not the minimum-image shortcut.
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        double dx = s.x[j] + a * box.lx - s.x[i], dy = s.y[j] + b * box.ly - s.y[i],
               dz = s.z[j] - s.z[i];
        if (dx * dx + dy * dy + dz * dz < rc * rc) out.insert(std::uint32_t(j));
      }
  }
  return out;
}

// The transposed copy against the rows it is made from: within each block the particles by
// decreasing row length (ties by slot) in groups of kLanes, as many columns per group as its
// longest row; every entry's slot in its particle's lane and column, naming its partner; every
// other slot of a group a dummy naming its lane's particle; and the slots naming each particle
// exactly those of the entries naming it, in increasing entry order, then padding.
void expect_transposed_copy_of_rows(const NeighbourList& list) {
  constexpr std::size_t L = NeighbourList::kLanes;
  const std::size_t n = list.reference_x().size(), groups = list.groups();
  ASSERT_EQ(groups, (n + L - 1) / L);
  std::vector<int> lane_of(n, -1), group_of(n, -1);
  for (std::size_t g = 0; g < groups; ++g)
    for (std::size_t l = 0; l < list.live_lanes(g); ++l) {
      const std::size_t i = list.members()[L * g + l];
      ASSERT_LT(i, n);
      ASSERT_EQ(lane_of[i], -1) << "particle " << i << " in two lanes";
      lane_of[i] = int(l), group_of[i] = int(g);
      ASSERT_EQ(i / kSumBlock, g / NeighbourList::kGroupsPerBlock)
          << "particle " << i << " outside its block";
      if (l > 0) {  // sorted within the block
        const std::size_t before = list.members()[L * g + l - 1];
        ASSERT_TRUE(list.count(before) > list.count(i) ||
                    (list.count(before) == list.count(i) && before < i));
      }
      if (l == 0 && g % NeighbourList::kGroupsPerBlock != 0) {
        const std::size_t before = list.members()[L * g - 1];
        ASSERT_TRUE(list.count(before) > list.count(i) ||
                    (list.count(before) == list.count(i) && before < i));
      }
    }
  for (std::size_t g = 0; g < groups; ++g) {
    ASSERT_EQ(list.column_firsts()[g + 1] - list.column_firsts()[g],
              list.count(list.members()[L * g]))
        << "group " << g << ": as many columns as its first (longest) row";
    for (std::size_t l = list.live_lanes(g); l < L; ++l)
      ASSERT_EQ(list.members()[L * g + l], list.members()[L * g]);
  }
  ASSERT_EQ(list.slots(), L * std::size_t(list.column_firsts()[groups]));
  std::vector<char> real(list.slots(), 0);
  std::vector<std::vector<std::uint32_t>> naming(n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_GE(lane_of[i], 0) << "particle " << i << " in no lane";
    for (std::size_t e = list.first(i); e < list.first(i + 1); ++e) {
      const std::size_t k = list.slot_of_entry(i, e), column = k / L;
      ASSERT_EQ(k, list.entry_slots()[e]);
      ASSERT_EQ(k % L, std::size_t(lane_of[i])) << "entry " << e;
      ASSERT_EQ(column, list.column_firsts()[group_of[i]] + (e - list.first(i))) << "entry " << e;
      ASSERT_EQ(list.slot_partners()[k], list.partner(e)) << "entry " << e;
      real[k] = 1;
      naming[list.partner(e)].push_back(std::uint32_t(k));
    }
  }
  std::size_t dummies = 0;
  for (std::size_t g = 0; g < groups; ++g)
    for (std::size_t c = list.column_firsts()[g]; c < list.column_firsts()[g + 1]; ++c)
      for (std::size_t l = 0; l < L; ++l)
        if (!real[L * c + l]) {
          ASSERT_EQ(list.slot_partners()[L * c + l], list.members()[L * g + l])
              << "dummy slot " << L * c + l;
          ++dummies;
        }
  ASSERT_EQ(dummies, list.slots() - list.entries());
  const std::size_t group = list.named_group();
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t* begin = list.named_slots() + list.named_offsets()[j];
    const std::uint32_t* end = list.named_slots() + list.named_offsets()[j + 1];
    ASSERT_EQ(std::size_t(end - begin), (naming[j].size() + group - 1) / group * group)
        << "particle " << j;
    ASSERT_EQ(std::vector<std::uint32_t>(begin, begin + naming[j].size()), naming[j])
        << "slots naming " << j;
    for (const std::uint32_t* r = begin + naming[j].size(); r != end; ++r)
      ASSERT_EQ(*r, list.padding_slot());
  }
}

TEST(Neighbour, EqualsBruteForceAfterManyStepsAndRebuilds) {
  // A small dense box so that many pairs cross the periodic sides.
  Scene sc = test::scene(
      "[particles]\nfilling_fraction = 0.25\n[box]\nsize_d = [8.0, 7.0, 6.0]\n"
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
      for (std::size_t e = fresh.first(i); e < fresh.first(i + 1); ++e)
        listed.insert(fresh.partner(e));
      ASSERT_EQ(listed.size(), fresh.count(i)) << "duplicate entries for particle " << i;
      ASSERT_EQ(listed, brute_force(s, i, box, fresh.cutoff()))
          << "particle " << i << " at step " << k;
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
      const std::vector<std::uint32_t> row(ordered.partners() + ordered.first(i),
                                           ordered.partners() + ordered.first(i + 1));
      ASSERT_TRUE(std::is_sorted(row.begin(), row.end())) << "row of slot " << i;
      ASSERT_EQ(std::set<std::uint32_t>(row.begin(), row.end()),
                brute_force(sorted, i, box, ordered.cutoff()))
          << "slot " << i << " at step " << k << ", re-ordered";
    }
    // (2) The running list, built steps ago, still holds every pair within reach.
    const NeighbourList& running = sim.neighbours();
    for (std::size_t i = 0; i < s.size(); ++i) {
      std::set<std::uint32_t> listed;
      for (std::size_t e = running.first(i); e < running.first(i + 1); ++e)
        listed.insert(running.partner(e));
      for (std::uint32_t j : brute_force(s, i, box, reach))
        ASSERT_TRUE(listed.count(j)) << i << "-" << j;
    }
    // (3) The transposed copy holds the rows (see expect_transposed_copy_of_rows).
    expect_transposed_copy_of_rows(running);
    ++checks;
  }
  EXPECT_EQ(checks, 12);
  EXPECT_GT(sim.neighbours().builds(), 20) << "the test must cross many rebuilds";
}

// A box long in x, several blocks of slots: storage runs along x first (the x cell never
// decreases with the slot), and each block lists exactly the blocks whose entries name its
// particles, itself included; the last block needs the first (pairs across the periodic ends).
TEST(Neighbour, BlocksNeededAreTheOwnersOfTheEntriesNamingTheirParticles) {
  Scene sc = test::scene(
      "[particles]\nfilling_fraction = 0.3\n[box]\nsize_d = [40.0, 6.0, 6.0]\n"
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
  const auto x_cell = [&](std::size_t i) {
    return std::min(ncx - 1, int(list.reference_x()[i] * (ncx / lx)));
  };
  for (std::size_t i = 1; i < n; ++i) ASSERT_LE(x_cell(i - 1), x_cell(i)) << "slot " << i;
  std::vector<std::set<std::uint32_t>> needs(nblocks);
  for (std::size_t b = 0; b < nblocks; ++b) needs[b].insert(std::uint32_t(b));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t e = list.first(i); e < list.first(i + 1); ++e)
      needs[list.partner(e) / kSumBlock].insert(std::uint32_t(i / kSumBlock));
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::vector<std::uint32_t> listed(list.needed_blocks_begin(b), list.needed_blocks_end(b));
    EXPECT_EQ(listed, std::vector<std::uint32_t>(needs[b].begin(), needs[b].end()))
        << "block " << b;
    EXPECT_EQ(list.first_owner_block(b), *needs[b].begin());
  }
  EXPECT_TRUE(needs[nblocks - 1].count(0))
      << "the last block needs the first across x's periodic ends";
}

// The contact states live per slot of the transposed copy; checkpoints keep them per row
// entry. They map both ways: a list restored from the reference positions and the states per
// entry holds every entry's state in its slot, and dummy slots separated.
TEST(Neighbour, ContactStatesMapBetweenEntriesAndSlots) {
  Scene sc = test::scene(
      "[particles]\nfilling_fraction = 0.3\n[box]\nsize_d = [12.0, 8.0, 8.0]\n"
      "[drive]\namplitude_d = 0.5\n[init]\nspeed = 0.05\n");
  Simulation sim(sc);
  for (int k = 0; k < 600; ++k) sim.step(false);
  const NeighbourList& list = sim.neighbours();
  const std::vector<std::uint8_t> states = list.contact_states();
  ASSERT_EQ(states.size(), list.entries());
  ASSERT_GT(std::count(states.begin(), states.end(), kTouching), 0)
      << "the scene must have touching pairs";
  State reference;
  reference.resize(list.reference_x().size());
  reference.x = list.reference_x(), reference.y = list.reference_y(),
  reference.z = list.reference_z();
  NeighbourList restored(list.box(), sim.derived().reach, sc.skin_d * sc.diameter);
  restored.restore(reference, states, list.builds());
  EXPECT_EQ(restored.contact_states(), states);
  std::vector<char> real(restored.slots(), 0);
  for (std::size_t i = 0; i < reference.size(); ++i)
    for (std::size_t e = restored.first(i); e < restored.first(i + 1); ++e) {
      ASSERT_EQ(restored.slot_states()[restored.slot_of_entry(i, e)], states[e]) << "entry " << e;
      real[restored.slot_of_entry(i, e)] = 1;
    }
  for (std::size_t k = 0; k < restored.slots(); ++k)
    if (!real[k]) {
      ASSERT_EQ(restored.slot_states()[k], std::uint64_t(kSeparated)) << "dummy slot " << k;
    }
}

}  // namespace
}  // namespace vdwgran
