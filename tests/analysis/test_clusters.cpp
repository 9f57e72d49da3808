// Cluster labels are deterministic (largest first, ties by smallest member) and a cluster
// that wraps around a periodic direction is detected.
#include <gtest/gtest.h>

#include "analysis/clusters.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

Box slab(double lx) {
  Box b;
  b.length = {lx, 10.0, 10.0};
  b.periodic = {true, true, false};
  return b;
}

TEST(Clusters, LabelsSortedBySizeThenSmallestIndex) {
  const Box box = slab(30.0);
  // Chains of touching particles: a 3-chain (0..2), a singleton (3), a 5-chain (4..8),
  // another 3-chain (9..11).
  Positions p;
  for (int k = 0; k < 3; ++k) p.push_back({1.0 + k, 5, 5});
  p.push_back({8.0, 5, 5});
  for (int k = 0; k < 5; ++k) p.push_back({12.0 + k, 5, 5});
  for (int k = 0; k < 3; ++k) p.push_back({20.0 + k, 2, 2});
  const std::vector<Pair> bonds = find_pairs(box, p, 1.01);
  const Clusters c = find_clusters(box, p.size(), bonds, std::vector<std::uint8_t>(p.size(), 1));
  ASSERT_EQ(c.size, (std::vector<int>{5, 3, 3, 1}));
  EXPECT_EQ(c.label, (std::vector<int>{1, 1, 1, 3, 0, 0, 0, 0, 0, 2, 2, 2}));
  for (const auto& s : c.spans) EXPECT_FALSE(s[0]);

  // Non-members are -1 and break chains.
  std::vector<std::uint8_t> member(p.size(), 1);
  member[6] = 0;
  const Clusters d = find_clusters(box, p.size(), bonds, member);
  EXPECT_EQ(d.label[6], -1);
  EXPECT_EQ(d.size, (std::vector<int>{3, 3, 2, 2, 1}));
}

TEST(Clusters, ChainAroundThePeriodicBoxSpans) {
  const Box box = slab(10.0);
  Positions ring, open;
  for (int k = 0; k < 10; ++k) ring.push_back({0.5 + k, 5, 5});  // touches its image
  for (int k = 0; k < 8; ++k) open.push_back({0.5 + k, 5, 5});
  for (const auto& [p, spans] : {std::pair{ring, true}, std::pair{open, false}}) {
    const std::vector<Pair> bonds = find_pairs(box, p, 1.01);
    const Clusters c = find_clusters(box, p.size(), bonds, std::vector<std::uint8_t>(p.size(), 1));
    ASSERT_EQ(c.size.size(), 1u);
    EXPECT_EQ(c.spans[0][0], spans);
    EXPECT_FALSE(c.spans[0][1]);
  }
}

TEST(Clusters, SolidBondMaskSplitsClusters) {
  const Box box = slab(30.0);
  Positions p;
  for (int k = 0; k < 6; ++k) p.push_back({1.0 + k, 5, 5});
  const std::vector<Pair> bonds = find_pairs(box, p, 1.01);
  std::vector<std::uint8_t> use(bonds.size(), 1);
  use[2] = 0;  // bond 2-3
  const Clusters c =
      find_clusters(box, p.size(), bonds, std::vector<std::uint8_t>(p.size(), 1), use);
  EXPECT_EQ(c.size, (std::vector<int>{3, 3}));
  EXPECT_EQ(c.label, (std::vector<int>{0, 0, 0, 1, 1, 1}));
}

}  // namespace
}  // namespace vdwgran::analysis
