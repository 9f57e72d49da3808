// The walls: both move together as z_w(t) = A(t) sin(2 pi nu t) (bottom) and Lz + z_w(t)
// (top), PHYSICS.md "Walls". A(t) follows drive.schedule; a new amplitude takes effect at the
// first period boundary (sin = 0) at or after its time, so the walls never jump.
#pragma once
#include <cmath>
#include <vector>

#include "sim/scene.hpp"

namespace vdwgran {

struct WallState {
  double z_bottom, z_top;  // m
  double velocity;         // m/s, both walls
  double amplitude_d;      // A(t) / d
};

class Drive {
 public:
  Drive(const Scene& s) : d_(s.diameter), lz_(s.size_d[2] * s.diameter), nu_(s.frequency) {
    steps_.push_back({0.0, s.amplitude_d});
    for (const auto& st : s.schedule)
      steps_.push_back({std::ceil(st.time_s * nu_) / nu_, st.amplitude_d});
  }
  double amplitude_d(double t) const {
    double a = steps_.front().amplitude_d;
    for (const auto& st : steps_)
      if (t >= st.time_s) a = st.amplitude_d;
    return a;
  }
  WallState at(double t) const {
    double a = amplitude_d(t) * d_, phase = 2.0 * M_PI * nu_ * t;
    double zb = a * std::sin(phase);
    return {zb, lz_ + zb, 2.0 * M_PI * nu_ * a * std::cos(phase), amplitude_d(t)};
  }

 private:
  double d_, lz_, nu_;
  std::vector<ScheduleStep> steps_;
};

}  // namespace vdwgran
