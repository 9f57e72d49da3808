#include "analysis/density.hpp"

#include <algorithm>
#include <cmath>

namespace vdwgran::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;

double cap_volume(double height, double radius) {
  if (height <= 0.0) return 0.0;
  height = std::min(height, 2.0 * radius);
  return kPi * height * height * (3.0 * radius - height) / 3.0;
}
}  // namespace

int x_profile_bins(const Box& box, double bin_width) {
  return std::max(1, static_cast<int>(std::lround(box.length[0] / bin_width)));
}

std::vector<double> x_profile(const Box& box, const Positions& positions, int n_bins) {
  std::vector<double> phi(n_bins, 0.0);
  const double width = box.length[0] / n_bins;
  for (const Vec3& p : positions) {
    int b = static_cast<int>(std::floor(p.x / width));
    b = std::clamp(b, 0, n_bins - 1);
    phi[b] += 1.0;
  }
  const double per_particle = (kPi / 6.0) / (width * box.length[1] * box.length[2]);
  for (double& v : phi) v *= per_particle;
  return phi;
}

double sphere_fraction_in_slab(double z, double radius, double lo, double hi) {
  z = std::clamp(z, lo, hi);
  const double sphere = 4.0 * kPi / 3.0 * radius * radius * radius;
  const double inside =
      sphere - cap_volume(radius - (z - lo), radius) - cap_volume(radius - (hi - z), radius);
  return std::max(inside, 0.0) / sphere;
}

std::vector<double> local_filling_fraction(const Box& box, const Positions& positions,
                                           const std::vector<int>& neighbours_within_radius,
                                           double radius) {
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (!box.periodic[k]) axis = k;
  }
  std::vector<double> phi(positions.size());
  const double r3 = radius * radius * radius;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    double f = 1.0;
    if (axis >= 0) {
      f = sphere_fraction_in_slab(positions[i][axis], radius, 0.5, box.length[axis] - 0.5);
    }
    phi[i] = (1.0 + neighbours_within_radius[i]) / (8.0 * std::max(f, 1e-12) * r3);
  }
  return phi;
}

}  // namespace vdwgran::analysis
