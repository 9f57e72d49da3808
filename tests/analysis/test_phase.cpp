// Phase labels of hand-built configurations, and the rules pinned at their thresholds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/frame_analysis.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

// The test box: 40 d x 7 sqrt(2) d (7 FCC cells) periodic, walls 10 d apart.
Box test_box(double lx = 40.0) {
  Box b;
  b.length = {lx, 7.0 * std::sqrt(2.0), 10.0};
  b.periodic = {true, true, false};
  return b;
}

Positions fcc_block(int nx, int ny, int nz, Vec3 offset) {
  const test::Configuration c = test::fcc(1);
  const double a = std::sqrt(2.0);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Positions p;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const Vec3& b : basis) p.push_back(offset + a * Vec3{i + b.x, j + b.y, k + b.z});
  return p;
}

FrameAnalysis analyse(const Box& box, const Positions& p) {
  AnalysisOptions o;
  const FrameAnalysis a = analyze_frame(box, p, o);
  std::printf(
      "%-16s N=%zu dense=%.3f plug=%.3f phi_loc plug/rest=%.3f/%.3f xtal(plug)=%.3f "
      "xtal(dense)=%.3f "
      "largest=%.3f spans=%d profile[%.3f, %.3f] mean_phi_loc=%.3f\n  -> %s\n",
      a.phase.label.c_str(), p.size(), a.metrics.dense_fraction, a.evidence.plug_fraction,
      a.evidence.plug_local_phi, a.evidence.rest_local_phi, a.metrics.plug_crystalline_fraction,
      a.metrics.dense_crystalline_fraction, a.evidence.largest_cluster_fraction,
      a.evidence.largest_cluster_spans_x, a.evidence.profile_min, a.evidence.profile_max,
      a.metrics.mean_local_phi, a.phase.reason.c_str());
  return a;
}

Positions with_gas(const Box& box, Positions p, std::size_t n_gas, double x0, double x1,
                   std::uint64_t seed, double min_distance = 1.3) {
  std::mt19937_64 rng(seed);
  const Positions gas = test::random_sequential(rng, box, n_gas, min_distance, x0, x1, 0.5, 9.5, p);
  p.insert(p.end(), gas.begin(), gas.end());
  return p;
}

TEST(Phase, FccSlabPlusDiluteGasIsPcGas) {
  const Box box = test_box();
  const Positions p = with_gas(box, fcc_block(8, 7, 6, {0.2, 0.0, 0.8}), 150, 15.0, 37.0, 1);
  const FrameAnalysis a = analyse(box, p);
  EXPECT_EQ(a.phase.label, "PC-gas");
  EXPECT_GT(a.metrics.dense_crystalline_fraction, 0.6);
  EXPECT_GT(a.metrics.plug_crystalline_fraction, 0.9);
  EXPECT_NEAR(a.metrics.dense_fraction, 1344.0 / p.size(), 0.02);
  // Bulk FCC: q6 0.5745 and Z = 12 dominate the dense part.
  int bulk = 0;
  for (std::size_t i = 0; i < 1344; ++i) bulk += a.z[i] == 12 && std::abs(a.q6[i] - 0.57452) < 1e-4;
  EXPECT_GT(bulk, 600);
  // The slab is one dense cluster and one solid cluster; gas particles are in neither.
  EXPECT_EQ(a.metrics.largest_dense_cluster, 1344);
  EXPECT_GT(a.metrics.largest_solid_cluster, 1200);
  EXPECT_EQ(a.dense_cluster_label[0], 0);
  EXPECT_EQ(a.dense_cluster_label.back(), -1);
}

TEST(Phase, RandomDensePackingPlusGasIsRcpGas) {
  const Box box = test_box();
  std::mt19937_64 rng(2);
  const Positions plug = test::relaxed_random_packing(rng, box, 1150, 0.5, 11.5, 0.5, 9.5, 400);
  const Positions p = with_gas(box, plug, 150, 16.0, 37.0, 3);
  const FrameAnalysis a = analyse(box, p);
  EXPECT_EQ(a.phase.label, "RCP-gas");
  EXPECT_LT(a.metrics.dense_crystalline_fraction, 0.1);
  EXPECT_GT(a.metrics.dense_fraction, 0.7);
}

TEST(Phase, UniformDiluteGasIsHomogeneousGas) {
  const Box box = test_box();
  const Positions p = with_gas(box, {}, 380, 0.0, box.length[0], 4);  // phi = 0.05
  const FrameAnalysis a = analyse(box, p);
  EXPECT_EQ(a.phase.label, "homogeneous-gas");
  EXPECT_LT(a.metrics.dense_fraction, 0.01);
}

TEST(Phase, UniformDenseFluidIsLiquid) {
  const Box box = test_box();
  const Positions p = with_gas(box, {}, 1890, 0.0, box.length[0], 5, 1.0);  // phi = 0.25
  ASSERT_EQ(p.size(), 1890u);
  const FrameAnalysis a = analyse(box, p);
  EXPECT_EQ(a.phase.label, "liquid");
}

// Uniform fluids across the liquid-gas line and above: a homogeneous state never has both a
// plug and a gas, whatever its filling fraction.
TEST(Phase, UniformFluidsAreHomogeneous) {
  const Box box = test_box();
  for (double phi : {0.10, 0.15, 0.20, 0.25, 0.30, 0.35}) {
    const std::size_t n = static_cast<std::size_t>(phi * box.volume() / (3.14159265 / 6.0));
    const Positions p = with_gas(box, {}, n, 0.0, box.length[0], 40 + int(100 * phi), 1.0);
    std::printf("uniform fluid phi %.2f (placed %zu of %zu)\n", phi, p.size(), n);
    const FrameAnalysis a = analyse(box, p);
    EXPECT_TRUE(a.phase.label == "liquid" || a.phase.label == "homogeneous-gas") << phi;
  }
}

// A fluid stratified between the walls, as the shaken gas is at strong driving: a denser layer
// in the middle, hot thin layers at the walls, the same all along x. Its dense particles join
// into one cluster much denser than the rest, as a plug would be, but the cluster wraps around
// x: no gas lies beside it along x, so it is not a plug. The A = 0.65 d run at phi = 0.23
// (40 x 10 x 18.5 d) is such a state: phi(z) in 1 d slabs 0.06 at the walls, 0.45 in the
// middle; its densest 62 % read a local phi of 0.40 against 0.19 outside, and it read RCP-gas
// before this rule.
TEST(Phase, StratifiedFluidIsHomogeneous) {
  Box box;
  box.length = {40.0, 10.0, 18.5};
  box.periodic = {true, true, false};
  int decided_by_the_wrap = 0;
  for (auto [middle, width] : {std::pair{0.40, 2.5}, {0.45, 3.0}, {0.50, 2.0}, {0.45, 4.0}}) {
    const auto phi = [middle = middle, width = width](double z) {
      const double u = (z - 9.25) / width;
      return 0.05 + (middle - 0.05) * std::exp(-0.5 * u * u);
    };
    std::mt19937_64 rng(60 + int(100 * middle) + int(10 * width));
    const Positions p = test::stratified_fluid(rng, box, phi, 200);
    const FrameAnalysis a = analyse(box, p);
    EXPECT_TRUE(a.phase.label == "liquid" || a.phase.label == "homogeneous-gas") << middle;
    EXPECT_TRUE(a.evidence.plug_spans_x) << middle;
    const PhaseThresholds t;
    decided_by_the_wrap +=
        a.evidence.plug_fraction >= t.plug_fraction &&
        a.evidence.plug_local_phi >= t.density_contrast * a.evidence.rest_local_phi;
  }
  // The wrap is what decides: without it, some of these would pass for a plug in a gas.
  EXPECT_GT(decided_by_the_wrap, 0);
}

// A plug that fills only part of the cross section reads low in the x profile (here about
// 0.27 and 0.36, against the 0.30 the old profile rule asked for); the plug is a dense
// cluster all the same.
TEST(Phase, PlugNarrowerThanTheCrossSectionIsPcGas) {
  const Box box = test_box();
  for (int cells_y : {3, 4}) {
    const Positions p =
        with_gas(box, fcc_block(8, cells_y, 6, {0.2, 0.3, 0.8}), 150, 15.0, 37.0, 7 + cells_y);
    const FrameAnalysis a = analyse(box, p);
    EXPECT_EQ(a.phase.label, "PC-gas") << cells_y;
    EXPECT_LT(a.evidence.profile_max, 0.40);
    EXPECT_GT(a.metrics.plug_crystalline_fraction, 0.6);
  }
}

// The state the profile rule called liquid: a plug of about a third of N in a gas whose
// profile minimum sits just above 0.15.
TEST(Phase, PlugInADenseGasIsCoexistence) {
  const Box box = test_box(100.0);
  const Positions plug = fcc_block(8, 7, 6, {0.2, 0.0, 0.8});
  const Positions p = with_gas(box, plug, 3600, 11.5, 99.5, 8, 1.0);
  const FrameAnalysis a = analyse(box, p);
  EXPECT_GT(a.evidence.profile_min, 0.15);
  EXPECT_NEAR(a.evidence.plug_fraction, 0.28, 0.05);
  EXPECT_EQ(a.phase.label, "PC-gas");
}

// Loose and hot crystals (spacing 1.05 d; 1.07 d with 0.03 d noise) are crystalline plugs.
TEST(Phase, LooseAndHotCrystalPlugsArePcGas) {
  const Box box = test_box();
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto [spacing, noise] : {std::pair{1.05, 0.0}, {1.07, 0.03}}) {
    Positions plug;
    for (const Vec3& v : fcc_block(7, 6, 5, {0.0, 0.0, 0.0})) {
      plug.push_back(Vec3{0.3, 0.3, 0.8} + spacing * v + noise * Vec3{g(rng), g(rng), g(rng)});
    }
    const Positions p = with_gas(box, plug, 150, 16.0, 37.0, 10);
    const FrameAnalysis a = analyse(box, p);
    EXPECT_EQ(a.phase.label, "PC-gas") << spacing;
    EXPECT_GT(a.metrics.plug_crystalline_fraction, 0.6) << spacing;
  }
}

// Nearly every particle in a plug that does not wrap around x and a thin gas: coexistence
// (the smoke runs' PC-gas states have 90-94 % dense particles).
TEST(Phase, BigPlugThinGasIsPcGas) {
  const Box box = test_box();
  const Positions p = with_gas(box, fcc_block(20, 7, 6, {0.2, 0.0, 0.8}), 40, 30.0, 39.0, 11);
  const FrameAnalysis a = analyse(box, p);
  EXPECT_EQ(a.phase.label, "PC-gas");
  EXPECT_GT(a.evidence.plug_fraction, 0.9);
}

TEST(Phase, CrystalSpanningTheBoxIsCluster) {
  const double a = std::sqrt(2.0);
  const Box box = test_box(28 * a);
  const Positions p = with_gas(box, fcc_block(28, 7, 3, {0.0, 0.0, 0.6}), 60, 0.0, 28 * a, 6);
  const FrameAnalysis r = analyse(box, p);
  EXPECT_EQ(r.phase.label, "cluster");
  EXPECT_EQ(r.cluster_label[0], 0);
}

TEST(PhaseRules, EachThresholdDecides) {
  const PhaseThresholds t;  // defaults, as documented in analysis/README.md
  EXPECT_DOUBLE_EQ(t.dense_local_phi, 0.30);
  EXPECT_DOUBLE_EQ(t.local_radius_d, 1.8);
  EXPECT_DOUBLE_EQ(t.plug_fraction, 0.10);
  EXPECT_DOUBLE_EQ(t.density_contrast, 2.0);
  EXPECT_DOUBLE_EQ(t.cluster_fraction, 0.90);
  EXPECT_DOUBLE_EQ(t.pc_crystalline_fraction, 0.30);
  EXPECT_DOUBLE_EQ(t.liquid_local_phi, 0.18);
  EXPECT_DOUBLE_EQ(t.solid_bond_threshold, 0.7);
  EXPECT_EQ(t.min_solid_bonds, 7);
  const AnalysisOptions o;
  EXPECT_DOUBLE_EQ(o.rc_d, 1.01);
  EXPECT_DOUBLE_EQ(o.solid_rc_d, 1.35);
  EXPECT_EQ(o.nucleus_size, 100);

  PhaseEvidence e;
  e.largest_cluster_fraction = 0.90;
  e.largest_cluster_spans_x = true;
  EXPECT_EQ(classify_phase(e, t).label, "cluster");
  e.largest_cluster_spans_x = false;  // a big plug that does not wrap around x
  e.plug_fraction = 0.10;
  e.plug_local_phi = 0.50;
  e.rest_local_phi = 0.25;
  e.plug_crystalline_fraction = 0.30;
  EXPECT_EQ(classify_phase(e, t).label, "PC-gas");
  e.plug_crystalline_fraction = 0.2999;
  EXPECT_EQ(classify_phase(e, t).label, "RCP-gas");
  e.plug_spans_x = true;  // a dense layer the whole length of the box: no gas beside it
  e.mean_local_phi = 0.18;
  EXPECT_EQ(classify_phase(e, t).label, "liquid");
  e.plug_spans_x = false;
  e.largest_cluster_fraction = 0.8999;
  e.largest_cluster_spans_x = true;
  EXPECT_EQ(classify_phase(e, t).label, "RCP-gas");
  e.rest_local_phi = 0.2501;
  e.mean_local_phi = 0.18;
  EXPECT_EQ(classify_phase(e, t).label, "liquid");
  e.mean_local_phi = 0.1799;
  EXPECT_EQ(classify_phase(e, t).label, "homogeneous-gas");
  e.rest_local_phi = 0.0;
  e.plug_fraction = 0.0999;
  EXPECT_EQ(classify_phase(e, t).label, "homogeneous-gas");
  EXPECT_NE(classify_phase(e, t).reason.find("0.1799"), std::string::npos);
}

}  // namespace
}  // namespace vdwgran::analysis
