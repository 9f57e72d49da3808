// The solid-bond test and a-CNA on structures of known order (issue 16): perfect, strained,
// loose and noisy FCC and HCP, BCC, a polycrystal of randomly oriented grains, and relaxed
// random packings. Crystals must read crystalline and be labelled with their own lattice;
// random packings must not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "analysis/cna.hpp"
#include "analysis/frame_analysis.hpp"
#include "analysis/neighbors.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

struct Reading {
  double crystalline = 0.0, largest_solid = 0.0;
  std::array<double, kStructureCount> shares{};
};

Reading read(const std::string& name, const test::Configuration& c) {
  AnalysisOptions o;
  const FrameAnalysis a = analyze_frame(c.box, c.positions, o);
  Reading r;
  r.crystalline = a.metrics.crystalline_fraction;
  r.largest_solid = a.metrics.largest_solid_cluster_fraction;
  r.shares = a.metrics.structure_fractions;
  std::printf(
      "%-34s N=%5zu crystalline %.4f largest solid %.4f | a-CNA FCC %.4f HCP %.4f BCC %.4f "
      "ICO %.4f other %.4f\n",
      name.c_str(), c.positions.size(), r.crystalline, r.largest_solid,
      r.shares[int(Structure::kFcc)], r.shares[int(Structure::kHcp)],
      r.shares[int(Structure::kBcc)], r.shares[int(Structure::kIco)],
      r.shares[int(Structure::kOther)]);
  return r;
}

double share(const Reading& r, Structure s) { return r.shares[int(s)]; }

TEST(Structure, PerfectLatticesAreLabelledExactly) {
  const Reading f = read("FCC perfect", test::fcc(5));
  EXPECT_EQ(f.crystalline, 1.0);
  EXPECT_EQ(share(f, Structure::kFcc), 1.0);
  const Reading h = read("HCP perfect", test::hcp(6, 4, 4));
  EXPECT_EQ(h.crystalline, 1.0);
  EXPECT_EQ(share(h, Structure::kHcp), 1.0);
  const Reading b = read("BCC perfect", test::bcc(6));
  EXPECT_EQ(share(b, Structure::kBcc), 1.0);
  // BCC: 8 neighbours at 1 d and 6 at 1.155 d are all within 1.35 d; d6 = 1 for each.
  EXPECT_EQ(b.crystalline, 1.0);
}

TEST(Structure, DistortedFccAndHcpKeepTheirLabels) {
  struct Case {
    const char* name;
    double spacing, strain, noise;
  };
  const Case cases[] = {{"strained 1%", 1.0, 0.01, 0.0},
                        {"strained 2%", 1.0, 0.02, 0.0},
                        {"loose 1.02", 1.02, 0.0, 0.0},
                        {"loose 1.05", 1.05, 0.0, 0.0},
                        {"loose 1.07", 1.07, 0.0, 0.0},
                        {"noise 0.01", 1.0, 0.0, 0.01},
                        {"noise 0.02", 1.0, 0.0, 0.02},
                        {"noise 0.03", 1.0, 0.0, 0.03},
                        {"loose 1.05 noise 0.03", 1.05, 0.0, 0.03}};
  for (const Case& k : cases) {
    const Reading f = read(std::string("FCC ") + k.name,
                           test::distorted(test::fcc(5), k.spacing, k.strain, k.noise, 11));
    EXPECT_GT(f.crystalline, 0.99) << k.name;
    EXPECT_GT(share(f, Structure::kFcc), 0.95) << k.name;
    const Reading h = read(std::string("HCP ") + k.name,
                           test::distorted(test::hcp(6, 4, 4), k.spacing, k.strain, k.noise, 12));
    EXPECT_GT(h.crystalline, 0.99) << k.name;
    EXPECT_GT(share(h, Structure::kHcp), 0.95) << k.name;
  }
}

TEST(Structure, NoisyBcc) {
  const Reading b = read("BCC noise 0.02", test::distorted(test::bcc(6), 1.0, 0.0, 0.02, 13));
  EXPECT_GT(share(b, Structure::kBcc), 0.9);
  EXPECT_GT(b.crystalline, 0.9);
}

TEST(Structure, PolycrystalOfFiveDiameterGrains) {
  const test::Configuration c = test::polycrystal(15.0, 27, 21, 200);
  const Reading p = read("polycrystal 27 grains of ~5 d", c);
  EXPECT_GT(p.crystalline, 0.5);
  // a-CNA needs a whole undisturbed shell: only grain interiors read FCC (a grain of radius
  // ~3 d keeps about (1.9/3.1)^3 ~ 0.23 of its particles), but nothing reads HCP/BCC/ICO.
  EXPECT_GT(share(p, Structure::kFcc), 0.15);
  EXPECT_LT(share(p, Structure::kHcp) + share(p, Structure::kBcc) + share(p, Structure::kIco),
            0.01);
  const Reading q = read("polycrystal + noise 0.02", test::distorted(c, 1.0, 0.0, 0.02, 22));
  EXPECT_GT(q.crystalline, 0.5);
}

TEST(Structure, RelaxedRandomPackingsAreNeitherCrystallineNorClosePacked) {
  for (double phi : {0.55, 0.58, 0.60, 0.62, 0.64}) {
    char name[64];
    std::snprintf(name, sizeof name, "random packing phi %.2f", phi);
    const Reading r = read(name, test::random_packing(2000, phi, 31, 300));
    EXPECT_LT(r.crystalline, 0.01) << name;
    EXPECT_LT(share(r, Structure::kFcc) + share(r, Structure::kHcp), 0.05) << name;
    EXPECT_LT(r.largest_solid, 0.01) << name;
  }
}

TEST(Structure, IcosahedronCentreIsIcosahedral) {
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
  const std::vector<std::uint8_t> st =
      adaptive_cna(NeighbourLists(p.size(), find_pairs(open, p, 1.35)));
  EXPECT_EQ(st[0], std::uint8_t(Structure::kIco));
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_EQ(st[i], std::uint8_t(Structure::kOther));
}

TEST(Structure, NeighbourOrderDoesNotDependOnThePairOrder) {
  const test::Configuration c = test::distorted(test::fcc(4), 1.0, 0.0, 0.02, 5);
  std::vector<Pair> pairs = find_pairs(c.box, c.positions, 1.35);
  const NeighbourLists a(c.positions.size(), pairs);
  std::reverse(pairs.begin(), pairs.end());
  const NeighbourLists b(c.positions.size(), pairs);
  for (std::size_t i = 0; i < c.positions.size(); ++i) {
    ASSERT_EQ(a.count(i), b.count(i));
    for (int k = 0; k < a.count(i); ++k) {
      ASSERT_EQ(a.of(i)[k].j, b.of(i)[k].j);
      if (k > 0) {
        ASSERT_LE(a.of(i)[k - 1].distance_squared, a.of(i)[k].distance_squared);
      }
    }
  }
  EXPECT_EQ(adaptive_cna(a), adaptive_cna(b));
}

}  // namespace
}  // namespace vdwgran::analysis
