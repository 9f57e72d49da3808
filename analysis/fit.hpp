// Least-squares fits of the analysis' time series.
#pragma once
#include <optional>
#include <vector>

namespace vdwgran::analysis {

// The slope b of the least-squares line y = a + b x through the points (x[k], y[k]); none with
// fewer than 3 points or when all x are equal.
std::optional<double> line_slope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace vdwgran::analysis
