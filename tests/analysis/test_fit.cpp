// The least-squares line of the growth rate, against slopes computed by hand.
#include <gtest/gtest.h>

#include <stdexcept>

#include "analysis/fit.hpp"

namespace vdwgran::analysis {
namespace {

TEST(LineSlope, ExactLineAndHandComputedScatter) {
  EXPECT_DOUBLE_EQ(line_slope({0, 1, 2}, {1, 3, 5}).value(), 2.0);
  // x mean 1.5, y mean 0.5: sum (x - 1.5)(y - 0.5) = 1, sum (x - 1.5)^2 = 5.
  EXPECT_NEAR(line_slope({0, 1, 2, 3}, {0, 1, 0, 1}).value(), 0.2, 1e-15);
  EXPECT_NEAR(line_slope({10, 20, 30}, {4, 4, 4}).value(), 0.0, 1e-15);
}

TEST(LineSlope, NoneWithoutThreePointsOrASpreadInX) {
  EXPECT_FALSE(line_slope({0, 1}, {0, 1}).has_value());
  EXPECT_FALSE(line_slope({}, {}).has_value());
  EXPECT_FALSE(line_slope({2, 2, 2}, {0, 1, 2}).has_value());
  EXPECT_THROW(line_slope({0, 1, 2}, {0, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace vdwgran::analysis
