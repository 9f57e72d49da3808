// Fixed-bin histograms and the peaks of a distribution.
#pragma once
#include <string>
#include <vector>

namespace vdwgran::analysis {

// Counts of values in n equal bins on [lo, hi]; the last bin is closed, so q6 = 1 (one
// neighbour) lands in it. Values outside [lo, hi] are clamped into the end bins.
std::vector<double> histogram(const std::vector<double>& values, int n_bins, double lo, double hi);

// Counts normalised to a probability density (integral 1); all zeros stay zeros.
std::vector<double> to_density(const std::vector<double>& counts, double bin_width);

std::vector<double> bin_edges(int n_bins, double lo, double hi);

struct PeakOptions {
  double smoothing_bins = 1.5;        // Gaussian sigma, in bins
  double min_relative_height = 0.10;  // of the highest smoothed bin
};

struct Peak {
  double position = 0.0;  // parabolic refinement of the smoothed maximum
  double height = 0.0;    // smoothed density there
};

// Local maxima of the Gaussian-smoothed histogram (density over bins of [lo, hi]).
std::vector<Peak> find_peaks(const std::vector<double>& density, double lo, double hi,
                             const PeakOptions& options);

}  // namespace vdwgran::analysis
