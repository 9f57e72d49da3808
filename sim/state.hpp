// The state of the system: structure-of-arrays, SI units (m, m/s, N, J).
// x and y are kept wrapped into [0, Lx) and [0, Ly); z lies between the walls.
#pragma once
#include <cstdint>
#include <vector>

namespace vdwgran {

struct State {
  long step = 0;
  std::vector<double> x, y, z;     // positions, m
  std::vector<double> vx, vy, vz;  // velocities at the full step, m/s
  std::vector<double> fx, fy, fz;  // forces of the last evaluation, N

  // Per-particle energy books, accumulated by the trapezoid rule every step, summed in
  // particle order when written (so the totals do not depend on the thread count).
  std::vector<double> wall_work;         // J, work of the wall forces on this particle
  std::vector<double> dissipated;        // J, its share of the dashpot losses
  std::vector<double> wall_power_prev;   // W, at the previous force evaluation
  std::vector<double> dissipation_prev;  // W, at the previous force evaluation
  std::vector<std::uint64_t> collisions;       // new pair contacts with a partner j > i
  std::vector<std::uint64_t> wall_collisions;  // new wall contacts
  std::vector<std::uint8_t> wall_touching;     // bit 0 bottom, bit 1 top, at the last evaluation

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &wall_work, &dissipated,
                    &wall_power_prev, &dissipation_prev})
      v->assign(n, 0.0);
    collisions.assign(n, 0);
    wall_collisions.assign(n, 0);
    wall_touching.assign(n, 0);
  }
};

}  // namespace vdwgran
