// The benchmark scenes, shared by the benchmarks and `make bench`.
#pragma once
#include <cmath>
#include <sstream>
#include <string>

#include "sim/scene.hpp"

namespace vdwgran::bench {

// The paper's box and parameters, the seeded dilute gas of PHYSICS.md.
inline Scene dilute_gas(double phi, long steps = 1000) {
  std::ostringstream os;
  os << "[particles]\nfilling_fraction = " << phi << "\n[drive]\namplitude_d = 0.46\n[run]\nsteps = " << steps
     << "\nthermo_every = 1000\nsnapshot_every = 1000000\n";
  return parse_scene_text(os.str(), "<bench dilute phi=" + std::to_string(phi) + ">");
}

// The paper's box with N = round(phi * 113063.7): a slightly compressed FCC block (nearest
// neighbours at 0.999 d, so every particle touches its 12 neighbours) spanning y and z
// holds `solid` of the particles; the rest is a gas placed on a coarse lattice outside it.
// With `jitter` > 0 each block particle is displaced by up to +-jitter d along each axis
// (a fixed pseudo-random pattern): a disordered plug in which about half the listed pairs touch,
// at random, as in the amorphous clusters of the quick-scale runs.
inline Scene dense_plug(double phi, double solid = 0.8, double jitter = 0.0) {
  const double lx = 160, ly = 20, lz = 18.5, a = 0.999 * std::sqrt(2.0);  // cubic FCC cell
  const long n = std::lround(phi * lx * ly * lz * 6 / M_PI);
  const long n_solid = std::lround(solid * double(n));
  const int cy = int(ly / a), cz = int((lz - 1.0) / a);  // cells across y and between the walls
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::ostringstream pos;
  long placed = 0;
  double x_end = 0;
  for (int cx = 0; placed < n_solid; ++cx)
    for (int iz = 0; iz < cz && placed < n_solid; ++iz)
      for (int iy = 0; iy < cy && placed < n_solid; ++iy)
        for (const auto& b : basis) {
          if (placed == n_solid) break;
          double x = 1.0 + (cx + b[0]) * a, y = (iy + b[1]) * a * (ly / (cy * a)), z = 0.75 + (iz + b[2]) * a;
          auto shake = [&](int axis) {  // in [-jitter, jitter): golden-ratio sequence
            return jitter * (2.0 * std::fmod(0.6180339887 * double(3 * placed + axis + 1), 1.0) - 1.0);
          };
          x += shake(0), y = std::fmod(y + shake(1) + ly, ly), z += shake(2);
          pos << (placed ? ",\n" : "") << "[" << x << ", " << y << ", " << z << "]";
          x_end = std::max(x_end, x);
          ++placed;
        }
  // Gas on a lattice of spacing 1.6 d in the rest of the box, with random-looking velocities.
  std::ostringstream vel;
  for (long k = 0; k < placed; ++k) vel << (k ? ",\n" : "") << "[0, 0, 0]";
  const double g = 1.6;
  for (double x = x_end + 2.0; x < lx - 1.0 && placed < n; x += g)
    for (double y = 0.5; y < ly - 0.5 && placed < n; y += g)
      for (double z = 1.0; z < lz - 1.0 && placed < n; z += g) {
        pos << ",\n[" << x << ", " << y << ", " << z << "]";
        double phase = 2.399963 * double(placed);  // golden-angle directions, speed 0.01 m/s
        double c = std::cos(phase), s = std::sin(phase), u = std::fmod(0.618034 * double(placed), 1.0) * 2 - 1;
        double r = std::sqrt(1 - u * u);
        vel << ",\n[" << 0.01 * r * c << ", " << 0.01 * r * s << ", " << 0.01 * u << "]";
        ++placed;
      }
  std::ostringstream os;
  os.precision(17);
  os << "[drive]\namplitude_d = 0.5\n[init]\nmode = \"explicit\"\npositions_d = [" << pos.str()
     << "]\nvelocities = [" << vel.str() << "]\n[run]\nthermo_every = 1000\nsnapshot_every = 1000000\n";
  return parse_scene_text(os.str(), "<bench dense plug>");
}

}  // namespace vdwgran::bench
