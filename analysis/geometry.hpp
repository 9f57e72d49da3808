// Points and the box the analysis works in. All lengths here are in units of the particle
// diameter d; the reader converts from metres once (analyze.cpp).
#pragma once
#include <array>
#include <cmath>
#include <vector>

namespace vdwgran::analysis {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
  double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
  double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
};
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(Vec3 a) { return std::sqrt(dot(a, a)); }

// A rectangular box with its origin at the corner [0, L). Periodic directions wrap; a
// non-periodic direction is the walled slab [0, L] (H5MD boundary "none").
struct Box {
  std::array<double, 3> length{1.0, 1.0, 1.0};
  std::array<bool, 3> periodic{true, true, false};

  double volume() const { return length[0] * length[1] * length[2]; }

  // Nearest periodic image of a separation vector (valid for |component| < 1.5 L).
  Vec3 minimum_image(Vec3 d) const {
    for (int k = 0; k < 3; ++k) {
      if (periodic[k]) d[k] -= length[k] * std::nearbyint(d[k] / length[k]);
    }
    return d;
  }

  // Wrap a point into [0, L) along the periodic directions.
  Vec3 wrap(Vec3 p) const {
    for (int k = 0; k < 3; ++k) {
      if (periodic[k]) {
        p[k] -= length[k] * std::floor(p[k] / length[k]);
        if (p[k] >= length[k]) p[k] = 0.0;  // -tiny wraps to L in floating point
      }
    }
    return p;
  }
};

using Positions = std::vector<Vec3>;

}  // namespace vdwgran::analysis
