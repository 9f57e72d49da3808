// The benchmark scenes, shared by the benchmarks and `make bench`.
#pragma once
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "sim/scene.hpp"

namespace vdwgran::bench {

// The paper's box and parameters, the seeded dilute gas of PHYSICS.md.
inline Scene dilute_gas(double phi, long steps = 1000) {
  std::ostringstream os;
  os << "[particles]\nfilling_fraction = " << phi
     << "\n[drive]\namplitude_d = 0.46\n[run]\nsteps = " << steps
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
          double x = 1.0 + (cx + b[0]) * a, y = (iy + b[1]) * a * (ly / (cy * a)),
                 z = 0.75 + (iz + b[2]) * a;
          auto shake = [&](int axis) {  // in [-jitter, jitter): golden-ratio sequence
            return jitter *
                   (2.0 * std::fmod(0.6180339887 * double(3 * placed + axis + 1), 1.0) - 1.0);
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
        double c = std::cos(phase), s = std::sin(phase),
               u = std::fmod(0.618034 * double(placed), 1.0) * 2 - 1;
        double r = std::sqrt(1 - u * u);
        vel << ",\n[" << 0.01 * r * c << ", " << 0.01 * r * s << ", " << 0.01 * u << "]";
        ++placed;
      }
  std::ostringstream os;
  os.precision(17);
  os << "[drive]\namplitude_d = 0.5\n[init]\nmode = \"explicit\"\npositions_d = [" << pos.str()
     << "]\nvelocities = [" << vel.str()
     << "]\n[run]\nthermo_every = 1000\nsnapshot_every = 1000000\n";
  return parse_scene_text(os.str(), "<bench dense plug>");
}

// A real coexistence state: the last frame (t = 30 s, a whole number of drive periods, so the
// walls are where a run from t = 0 puts them) of a 30 s run at phi = 0.20, A = 0.55 d,
// H_shift/H = 3.125e5 in the 40 x 10 x 18.5 d box (N = 2827: a partly crystalline plug in a hot
// gas), continued at that run's dt and skin. bench/coexistence_state.txt (written by
// bench/make_coexistence_state.py) holds the scene keys it copies and, per particle, x y z in d
// and vx vy vz in m/s.
inline std::string coexistence_state_path() {
  return VDWGRAN_SOURCE_DIR "/bench/coexistence_state.txt";
}

inline Scene coexistence(long steps = 1000) {
  std::ifstream in(coexistence_state_path());
  if (!in) throw std::runtime_error("cannot read " + coexistence_state_path());
  std::ostringstream pos, vel, keys;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0 && line.find(" = ") != std::string::npos) {
      keys << line.substr(2) << "\n";  // "table.key = value": a dotted key of TOML
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    std::string q[6];
    for (auto& v : q) row >> v;
    pos << (n ? ",\n" : "") << "[" << q[0] << ", " << q[1] << ", " << q[2] << "]";
    vel << (n ? ",\n" : "") << "[" << q[3] << ", " << q[4] << ", " << q[5] << "]";
    ++n;
  }
  std::ostringstream os;
  os << keys.str() << "init.mode = \"explicit\"\ninit.positions_d = [" << pos.str()
     << "]\ninit.velocities = [" << vel.str() << "]\nrun.steps = " << steps
     << "\nrun.thermo_every = 1000\nrun.snapshot_every = 1000000\n";
  return parse_scene_text(os.str(), "<bench coexistence state>");
}

}  // namespace vdwgran::bench
