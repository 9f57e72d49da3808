#include "analysis/histogram.hpp"

#include <algorithm>
#include <cmath>

namespace vdwgran::analysis {

std::vector<double> histogram(const std::vector<double>& values, int n_bins, double lo, double hi) {
  std::vector<double> counts(n_bins, 0.0);
  const double width = (hi - lo) / n_bins;
  for (double v : values) {
    int b = static_cast<int>(std::floor((v - lo) / width));
    counts[std::clamp(b, 0, n_bins - 1)] += 1.0;
  }
  return counts;
}

std::vector<double> to_density(const std::vector<double>& counts, double bin_width) {
  double total = 0.0;
  for (double c : counts) total += c;
  std::vector<double> out(counts.size(), 0.0);
  if (total > 0.0) {
    for (std::size_t k = 0; k < counts.size(); ++k) out[k] = counts[k] / (total * bin_width);
  }
  return out;
}

std::vector<double> bin_edges(int n_bins, double lo, double hi) {
  std::vector<double> edges(n_bins + 1);
  for (int k = 0; k <= n_bins; ++k) edges[k] = lo + (hi - lo) * k / n_bins;
  return edges;
}

std::vector<Peak> find_peaks(const std::vector<double>& density, double lo, double hi,
                             const PeakOptions& options) {
  const int n = static_cast<int>(density.size());
  std::vector<double> smooth(n, 0.0);
  const double sigma = options.smoothing_bins;
  const int reach = sigma > 0.0 ? static_cast<int>(std::ceil(4.0 * sigma)) : 0;
  for (int k = 0; k < n; ++k) {
    double sum = 0.0, weight = 0.0;
    for (int j = std::max(0, k - reach); j <= std::min(n - 1, k + reach); ++j) {
      const double w = sigma > 0.0 ? std::exp(-0.5 * (j - k) * (j - k) / (sigma * sigma)) : 1.0;
      sum += w * density[j];
      weight += w;
    }
    smooth[k] = sum / weight;
  }
  const double top = n > 0 ? *std::max_element(smooth.begin(), smooth.end()) : 0.0;
  std::vector<Peak> peaks;
  if (!(top > 0.0)) return peaks;
  const double width = (hi - lo) / n;
  for (int k = 0; k < n; ++k) {
    const double left = k > 0 ? smooth[k - 1] : -1.0;
    const double right = k + 1 < n ? smooth[k + 1] : -1.0;
    if (!(smooth[k] > left && smooth[k] >= right)) continue;
    if (smooth[k] < options.min_relative_height * top) continue;
    double shift = 0.0;
    if (k > 0 && k + 1 < n) {
      const double curvature = smooth[k - 1] - 2.0 * smooth[k] + smooth[k + 1];
      if (curvature < 0.0) shift = 0.5 * (smooth[k - 1] - smooth[k + 1]) / curvature;
    }
    peaks.push_back(Peak{lo + (k + 0.5 + shift) * width, smooth[k]});
  }
  return peaks;
}

}  // namespace vdwgran::analysis
