// Time to analyse one 26,000-particle frame in the paper's box (160 x 20 x 18.5 d): an FCC
// plug of 20,160 particles and 5,840 gas particles, single thread, g(r) to 5 d included.
// Prints the median of five runs; the bound only catches gross regressions.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/frame_analysis.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

TEST(Timing, TwentySixThousandParticleFrame) {
  Box box;
  box.length = {160.0, 20.0, 18.5};
  box.periodic = {true, true, false};
  const double a = std::sqrt(2.0);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Positions p;
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 14; ++j)
      for (int i = 0; i < 30; ++i)
        for (const Vec3& b : basis)
          p.push_back(Vec3{1.0, 0.1, 0.7} + a * Vec3{i + b.x, j + b.y, k + b.z});
  std::mt19937_64 rng(1);
  const Positions gas = test::uniform_points(rng, 26000 - p.size(), 46.0, 158.0, 20.0, 0.5, 18.0);
  p.insert(p.end(), gas.begin(), gas.end());
  ASSERT_EQ(p.size(), 26000u);

  AnalysisOptions o;
  std::vector<double> seconds;
  FrameAnalysis result;
  for (int run = 0; run < 5; ++run) {
    RdfHistogram rdf(o.rdf_r_max_d, o.rdf_dr_d);
    const auto start = std::chrono::steady_clock::now();
    result = analyze_frame(box, p, o, &rdf);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::vector<double> short_range;  // the same without g(r)
  for (int run = 0; run < 5; ++run) {
    const auto start = std::chrono::steady_clock::now();
    analyze_frame(box, p, o, nullptr);
    short_range.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(short_range.begin(), short_range.end());
  std::printf("26000-particle frame without g(r): median %.3f s\n", short_range[2]);
  std::sort(seconds.begin(), seconds.end());
  std::printf(
      "26000-particle frame: median %.3f s (min %.3f, max %.3f) over 5 runs, one thread; "
      "phase %s\n",
      seconds[2], seconds[0], seconds[4], result.phase.label.c_str());
  EXPECT_EQ(result.phase.label, "PC-gas");
  EXPECT_LT(seconds[2], 5.0);
}

}  // namespace
}  // namespace vdwgran::analysis
