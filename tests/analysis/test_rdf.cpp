// g(r) of uniform random points in the walled box is 1 within statistical error with the
// slab correction, and its cumulative count equals a brute-force pair count.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/neighbors.hpp"
#include "analysis/rdf.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

Box walled_box() {
  Box b;
  b.length = {16.0, 12.0, 8.0};
  b.periodic = {true, true, false};
  return b;
}

RdfHistogram sample(const Box& box, double z0, double z1, int frames, std::size_t n, double r_max,
                    double dr, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  RdfHistogram h(r_max, dr);
  for (int f = 0; f < frames; ++f) {
    const Positions p = test::uniform_points(rng, n, 0.0, box.length[0], box.length[1], z0, z1);
    CellList cells(box, p, h.r_max());
    cells.for_each_pair(
        [&](std::int32_t, std::int32_t, Vec3, double r2) { h.add_pair(std::sqrt(r2)); });
    h.add_frame();
  }
  return h;
}

// Every bin beyond r_min within 4.5 sigma (Poisson on the pair count) and the mean over
// all bins within 0.5%.
void expect_flat(const RdfHistogram& h, const Rdf& g, double r_min) {
  double sum = 0.0;
  int bins = 0;
  for (std::size_t k = 0; k < g.g.size(); ++k) {
    if (g.r_lo[k] < r_min) continue;
    const double sigma = 1.0 / std::sqrt(std::max(1.0, h.pair_counts()[k]));
    EXPECT_NEAR(g.g[k], 1.0, 4.5 * sigma) << "r=" << g.r_mid[k];
    sum += g.g[k];
    ++bins;
  }
  EXPECT_NEAR(sum / bins, 1.0, 0.005);
}

TEST(Rdf, UniformPointsInSlabAreFlatWithSlabCorrection) {
  const Box box = walled_box();
  const RdfHistogram h = sample(box, 0.0, box.length[2], 20, 3000, 6.0, 0.1, 1);
  const Rdf g = normalise_rdf(h, box, 3000, RdfNormalisation::kSlab);
  EXPECT_EQ(g.normalisation, "slab");
  EXPECT_DOUBLE_EQ(g.slab_thickness, 8.0);
  expect_flat(h, g, 0.5);
  // Without the correction the plain Eq. (6) falls off as 1 - r/(2 Lz).
  const Rdf plain = normalise_rdf(h, box, 3000, RdfNormalisation::kNone);
  const std::size_t k = 55;  // r = 5.55
  EXPECT_NEAR(plain.g[k], 1.0 - plain.r_mid[k] / (2.0 * 8.0), 0.01);
}

TEST(Rdf, CentresInAccessibleSlabAreFlatWithAccessibleCorrection) {
  const Box box = walled_box();
  const RdfHistogram h = sample(box, 0.5, box.length[2] - 0.5, 20, 3000, 6.0, 0.1, 2);
  const Rdf g = normalise_rdf(h, box, 3000, RdfNormalisation::kSlabAccessible);
  EXPECT_EQ(g.normalisation, "slab-accessible");
  EXPECT_DOUBLE_EQ(g.slab_thickness, 7.0);
  expect_flat(h, g, 0.5);
}

TEST(Rdf, CumulativeCountEqualsBruteForce) {
  const Box box = walled_box();
  std::mt19937_64 rng(3);
  const Positions p = test::uniform_points(rng, 1200, 0.0, 16.0, 12.0, 0.0, 8.0);
  RdfHistogram h(5.0, 0.05);
  CellList cells(box, p, h.r_max());
  cells.for_each_pair(
      [&](std::int32_t, std::int32_t, Vec3, double r2) { h.add_pair(std::sqrt(r2)); });
  h.add_frame();
  const Rdf g = normalise_rdf(h, box, p.size(), RdfNormalisation::kSlab);
  std::vector<double> brute(h.bins(), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double r = norm(box.minimum_image(p[j] - p[i]));
      const std::size_t k = static_cast<std::size_t>(r / h.dr());
      if (k < brute.size()) brute[k] += 1.0;
    }
  }
  double cumulative = 0.0;
  for (std::size_t k = 0; k < brute.size(); ++k) {
    cumulative += brute[k];
    ASSERT_EQ(g.cumulative_pairs[k], cumulative) << "r < " << (k + 1) * h.dr();
  }
  EXPECT_GT(cumulative, 1e4);
}

TEST(Rdf, EdgeFractionIsTheSlabAverage) {
  // f(r) = 1 - r/(2H): check the closed form against a direct average over heights.
  const double h = 8.0, r = 3.0;
  double direct = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double z = (k + 0.5) * h / n;
    direct += (std::min(z + r, h) - std::max(z - r, 0.0)) / (2.0 * r) / n;
  }
  EXPECT_NEAR(direct, 1.0 - r / (2.0 * h), 1e-6);
}

TEST(Rdf, LimitsFollowTheBox) {
  const Box box = walled_box();
  EXPECT_DOUBLE_EQ(rdf_r_max_limit(box, RdfNormalisation::kSlab), 6.0);  // Ly / 2
  Box thin = box;
  thin.length[2] = 4.0;
  EXPECT_DOUBLE_EQ(rdf_r_max_limit(thin, RdfNormalisation::kSlabAccessible), 3.0);
  EXPECT_THROW(rdf_normalisation_from_string("bogus"), std::invalid_argument);
}

}  // namespace
}  // namespace vdwgran::analysis
