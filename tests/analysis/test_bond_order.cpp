// q6, q4 and Z of perfect lattices (exact values, e.g. freud's test battery and
// PHYSICS.md), the same after random rotations, locality of q6, and solid bonds.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>

#include "analysis/bond_order.hpp"
#include "analysis/neighbors.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

struct Expected {
  const char* name;
  test::Configuration config;
  double q6, q4;
  int z;
};

std::vector<Expected> lattices() {
  return {{"FCC", test::fcc(4), 0.57452, 0.19094, 12},
          {"HCP", test::hcp(6, 4, 4), 0.48476, 0.09722, 12},
          {"BCC", test::bcc(5), 0.62854, 0.50918, 8},
          {"SC", test::sc(5), 0.35355, 0.76376, 6}};
}

TEST(BondOrder, PerfectLatticesInPeriodicBoxes) {
  for (const Expected& e : lattices()) {
    const auto& c = e.config;
    const std::vector<Pair> bonds = find_pairs(c.box, c.positions, 1.01);
    const std::vector<int> z = coordination(c.positions.size(), bonds);
    const BondOrder q6 = bond_order(c.positions.size(), bonds, 6);
    const BondOrder q4 = bond_order(c.positions.size(), bonds, 4);
    for (std::size_t i = 0; i < c.positions.size(); ++i) {
      ASSERT_EQ(z[i], e.z) << e.name << " particle " << i;
      ASSERT_NEAR(q6.q[i], e.q6, 5e-6) << e.name << " particle " << i;
      ASSERT_NEAR(q4.q[i], e.q4, 5e-6) << e.name << " particle " << i;
    }
    std::printf("%s: N=%zu Z=%d q6=%.6f q4=%.6f\n", e.name, c.positions.size(), z[0], q6.q[0],
                q4.q[0]);
  }
}

TEST(BondOrder, RandomlyRotatedLattices) {
  // A rotated lattice no longer fits a periodic box: rotate a finite block in open space and
  // look at the particles deep inside it.
  std::mt19937_64 rng(2024);
  for (const Expected& e : lattices()) {
    for (int trial = 0; trial < 3; ++trial) {
      const auto rot = test::random_rotation(rng);
      Box open;
      open.periodic = {false, false, false};
      Positions p;
      Vec3 centre{0.5 * e.config.box.length[0], 0.5 * e.config.box.length[1],
                  0.5 * e.config.box.length[2]};
      for (const Vec3& v : e.config.positions) p.push_back(test::rotate(rot, v - centre));
      const std::vector<Pair> bonds = find_pairs(open, p, 1.01);
      const std::vector<int> z = coordination(p.size(), bonds);
      const BondOrder q6 = bond_order(p.size(), bonds, 6);
      const BondOrder q4 = bond_order(p.size(), bonds, 4);
      int inside = 0;
      double q6_seen = 0.0, q4_seen = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (norm(p[i]) > 1.2) continue;  // the block is >= 5.6 d wide: its shell is complete
        ++inside;
        EXPECT_EQ(z[i], e.z) << e.name;
        EXPECT_NEAR(q6.q[i], e.q6, 5e-6) << e.name << " trial " << trial;
        EXPECT_NEAR(q4.q[i], e.q4, 5e-6) << e.name << " trial " << trial;
        q6_seen = q6.q[i];
        q4_seen = q4.q[i];
      }
      EXPECT_GT(inside, 0) << e.name;
      std::printf("%s rotated (trial %d): %d inner particles, q6=%.6f q4=%.6f\n", e.name, trial,
                  inside, q6_seen, q4_seen);
    }
  }
}

TEST(BondOrder, IcosahedronCentre) {
  // PHYSICS.md: q6 = 0.66332; q4 = 0 by icosahedral symmetry.
  const double g = (1.0 + std::sqrt(5.0)) / 2.0, s = 1.0 / std::sqrt(1.0 + g * g);
  Positions p = {{0, 0, 0}};
  for (double a : {-1.0, 1.0}) {
    for (double b : {-g, g}) {
      p.push_back(s * Vec3{0, a, b});
      p.push_back(s * Vec3{a, b, 0});
      p.push_back(s * Vec3{b, 0, a});
    }
  }
  Box open;
  open.periodic = {false, false, false};
  const std::vector<Pair> all = find_pairs(open, p, 1.01);
  std::vector<Pair> spokes;
  for (const Pair& b : all) {
    if (b.i == 0) spokes.push_back(b);
  }
  ASSERT_EQ(spokes.size(), 12u);
  EXPECT_NEAR(bond_order(p.size(), spokes, 6).q[0], 0.66332, 5e-6);
  EXPECT_NEAR(bond_order(p.size(), spokes, 4).q[0], 0.0, 1e-12);
}

TEST(BondOrder, NoNeighboursGivesZeroAndOneNeighbourGivesOne) {
  Box box;
  box.length = {20, 20, 20};
  const Positions p = {{1, 1, 1}, {5, 5, 5}, {5.9, 5.2, 5.1}};
  const std::vector<Pair> bonds = find_pairs(box, p, 1.01);
  const BondOrder q6 = bond_order(p.size(), bonds, 6);
  EXPECT_EQ(q6.q[0], 0.0);
  EXPECT_NEAR(q6.q[1], 1.0, 1e-12);
  EXPECT_NEAR(q6.q[2], 1.0, 1e-12);
}

TEST(BondOrder, MovingOneParticleChangesItAndItsTwelveNeighboursOnly) {
  test::Configuration c = test::fcc(4);
  const std::vector<Pair> before_bonds = find_pairs(c.box, c.positions, 1.01);
  const BondOrder before = bond_order(c.positions.size(), before_bonds, 6);
  const int moved = 37;
  std::set<int> expected = {moved};
  for (const Pair& b : before_bonds) {
    if (b.i == moved) expected.insert(b.j);
    if (b.j == moved) expected.insert(b.i);
  }
  ASSERT_EQ(expected.size(), 13u);
  c.positions[moved] = c.box.wrap(c.positions[moved] + Vec3{0.004, -0.002, 0.003});
  const std::vector<Pair> after_bonds = find_pairs(c.box, c.positions, 1.01);
  ASSERT_EQ(after_bonds.size(), before_bonds.size());
  const BondOrder after = bond_order(c.positions.size(), after_bonds, 6);
  for (std::size_t i = 0; i < c.positions.size(); ++i) {
    if (expected.count(int(i))) {
      EXPECT_GT(std::abs(after.q[i] - before.q[i]), 1e-7) << "particle " << i;
    } else {
      EXPECT_EQ(after.q[i], before.q[i]) << "particle " << i;
    }
  }
}

TEST(SolidBonds, CrystalsAreCrystallineAndRandomPointsAreNot) {
  for (const Expected& e : lattices()) {
    const auto& c = e.config;
    const std::vector<Pair> bonds = find_pairs(c.box, c.positions, 1.01);
    const BondOrder q6 = bond_order(c.positions.size(), bonds, 6);
    const SolidBonds s = solid_bonds(q6, bonds, 0.7, 7);
    for (std::size_t i = 0; i < c.positions.size(); ++i) {
      ASSERT_EQ(s.count[i], e.z) << e.name;  // identical environments: d6 = 1 for every bond
      // SC has only 6 neighbours, below the 7 solid bonds asked for.
      ASSERT_EQ(bool(s.crystalline[i]), e.z >= 7) << e.name;
    }
    EXPECT_NEAR(normalised_bond_product(q6, bonds[0].i, bonds[0].j), 1.0, 1e-12);
  }
  std::mt19937_64 rng(5);
  Box box;
  box.length = {10, 10, 10};
  const Positions p = test::uniform_points(rng, 3000, 0, 10, 10, 0, 10);  // ~3 per d^3
  const std::vector<Pair> bonds = find_pairs(box, p, 1.01);
  const SolidBonds s = solid_bonds(bond_order(p.size(), bonds, 6), bonds, 0.7, 7);
  int crystalline = 0;
  for (auto c : s.crystalline) crystalline += c;
  EXPECT_LT(crystalline, 0.02 * p.size());
}

}  // namespace
}  // namespace vdwgran::analysis
