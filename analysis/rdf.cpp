#include "analysis/rdf.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vdwgran::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;

int walled_axis(const Box& box) {
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (!box.periodic[k]) {
      if (axis >= 0) {
        throw std::invalid_argument(
            "the slab normalisation of g(r) needs exactly one walled direction");
      }
      axis = k;
    }
  }
  return axis;
}
}  // namespace

std::string to_string(RdfNormalisation n) {
  switch (n) {
    case RdfNormalisation::kSlab:
      return "slab";
    case RdfNormalisation::kSlabAccessible:
      return "slab-accessible";
    case RdfNormalisation::kNone:
      return "none";
    case RdfNormalisation::kPeriodic:
      return "periodic";
  }
  return "?";
}

RdfNormalisation rdf_normalisation_from_string(const std::string& name) {
  if (name == "slab") return RdfNormalisation::kSlab;
  if (name == "slab-accessible") return RdfNormalisation::kSlabAccessible;
  if (name == "none") return RdfNormalisation::kNone;
  throw std::invalid_argument("unknown g(r) normalisation '" + name +
                              "' (allowed: slab, slab-accessible, none)");
}

RdfHistogram::RdfHistogram(double r_max, double dr) : r_max_(r_max), dr_(dr) {
  if (!(dr > 0.0) || !(r_max >= dr)) throw std::invalid_argument("g(r) needs 0 < dr <= r_max");
  counts_.assign(static_cast<std::size_t>(std::floor(r_max / dr + 1e-9)), 0.0);
  r_max_ = dr_ * counts_.size();
}

void RdfHistogram::merge(const RdfHistogram& other) {
  for (std::size_t k = 0; k < counts_.size(); ++k) counts_[k] += other.counts_[k];
  frames_ += other.frames_;
}

double rdf_r_max_limit(const Box& box, RdfNormalisation normalisation) {
  double limit = 1e300;
  for (int k = 0; k < 3; ++k) {
    if (box.periodic[k]) limit = std::min(limit, 0.5 * box.length[k]);
  }
  const int axis = walled_axis(box);
  if (axis >= 0 && normalisation != RdfNormalisation::kNone) {
    const double h = box.length[axis] - (normalisation == RdfNormalisation::kSlabAccessible);
    limit = std::min(limit, h);
  }
  return limit;
}

Rdf normalise_rdf(const RdfHistogram& histogram, const Box& box, std::size_t n_particles,
                  RdfNormalisation normalisation) {
  const int axis = walled_axis(box);
  if (axis < 0) normalisation = RdfNormalisation::kPeriodic;
  Rdf out;
  out.normalisation = to_string(normalisation);
  double h = axis >= 0 ? box.length[axis] : 0.0;
  out.volume = box.volume();
  if (normalisation == RdfNormalisation::kSlabAccessible) {
    h -= 1.0;
    out.volume = out.volume / box.length[axis] * h;
  }
  out.slab_thickness = h;
  const bool corrected = normalisation == RdfNormalisation::kSlab ||
                         normalisation == RdfNormalisation::kSlabAccessible;

  const double n = static_cast<double>(n_particles);
  const double frames = std::max(1, histogram.frames());
  const double dr = histogram.dr();
  double cumulative = 0.0;
  for (std::size_t k = 0; k < histogram.bins(); ++k) {
    const double r1 = k * dr, r2 = (k + 1) * dr;
    const double shell = 4.0 * kPi / 3.0 * (r2 * r2 * r2 - r1 * r1 * r1);
    double f = 1.0;
    if (corrected) {
      f = 1.0 -
          3.0 / (8.0 * h) * (std::pow(r2, 4) - std::pow(r1, 4)) / (r2 * r2 * r2 - r1 * r1 * r1);
    }
    const double ordered_pairs = 2.0 * histogram.pair_counts()[k] / frames;
    const double ideal = n * (n - 1.0) / out.volume * shell * f;
    cumulative += histogram.pair_counts()[k] / frames;
    out.r_lo.push_back(r1);
    out.r_mid.push_back(0.5 * (r1 + r2));
    out.g.push_back(ideal > 0.0 ? ordered_pairs / ideal : 0.0);
    out.edge_fraction.push_back(f);
    out.cumulative_pairs.push_back(cumulative);
  }
  return out;
}

}  // namespace vdwgran::analysis
