#include "support.hpp"

#include <cmath>
#include <limits>

#include "analysis/neighbors.hpp"
#include "h5/h5.hpp"

namespace vdwgran::analysis::test {

namespace {

Configuration lattice(const std::vector<Vec3>& basis, Vec3 cell, std::array<int, 3> n) {
  Configuration c;
  c.box.length = {cell.x * n[0], cell.y * n[1], cell.z * n[2]};
  c.box.periodic = {true, true, true};
  for (int k = 0; k < n[2]; ++k) {
    for (int j = 0; j < n[1]; ++j) {
      for (int i = 0; i < n[0]; ++i) {
        for (const Vec3& b : basis) {
          c.positions.push_back(Vec3{(i + b.x) * cell.x, (j + b.y) * cell.y, (k + b.z) * cell.z});
        }
      }
    }
  }
  return c;
}

}  // namespace

Configuration fcc(int n) {
  const double a = std::sqrt(2.0);
  return lattice({{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}}, {a, a, a}, {n, n, n});
}

Configuration hcp(int nx, int ny, int nz) {
  // A layers at z = 0, B layers at z = c/2 shifted by (a/2, a/(2 sqrt 3)), in cell units.
  const double c = std::sqrt(8.0 / 3.0);
  return lattice({{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 1.0 / 6.0, 0.5}, {0, 2.0 / 3.0, 0.5}},
                 {1.0, std::sqrt(3.0), c}, {nx, ny, nz});
}

Configuration bcc(int n) {
  const double a = 2.0 / std::sqrt(3.0);
  return lattice({{0, 0, 0}, {0.5, 0.5, 0.5}}, {a, a, a}, {n, n, n});
}

Configuration sc(int n) { return lattice({{0, 0, 0}}, {1.0, 1.0, 1.0}, {n, n, n}); }

std::array<std::array<double, 3>, 3> random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  double w = g(rng), x = g(rng), y = g(rng), z = g(rng);
  const double s = std::sqrt(w * w + x * x + y * y + z * z);
  w /= s, x /= s, y /= s, z /= s;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
           {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
           {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

Vec3 rotate(const std::array<std::array<double, 3>, 3>& r, Vec3 v) {
  return {r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
          r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
          r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z};
}

Positions uniform_points(std::mt19937_64& rng, std::size_t n, double x0, double x1, double ly,
                         double z0, double z1) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Positions p(n);
  for (Vec3& v : p) v = {x0 + (x1 - x0) * u(rng), ly * u(rng), z0 + (z1 - z0) * u(rng)};
  return p;
}

Positions random_sequential(std::mt19937_64& rng, const Box& box, std::size_t n,
                            double min_distance, double x0, double x1, double z0, double z1,
                            const Positions& existing) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Positions all = existing, added;
  const double d2 = min_distance * min_distance;
  for (std::size_t tries = 0; added.size() < n && tries < 200 * n; ++tries) {
    const Vec3 p =
        box.wrap({x0 + (x1 - x0) * u(rng), box.length[1] * u(rng), z0 + (z1 - z0) * u(rng)});
    bool ok = true;
    for (const Vec3& q : all) {
      const Vec3 d = box.minimum_image(q - p);
      if (dot(d, d) < d2) {
        ok = false;
        break;
      }
    }
    if (ok) {
      all.push_back(p);
      added.push_back(p);
    }
  }
  return added;
}

Positions relaxed_random_packing(std::mt19937_64& rng, const Box& box, std::size_t n, double x0,
                                 double x1, double z0, double z1, int iterations) {
  Positions p = uniform_points(rng, n, x0, x1, box.length[1], z0, z1);
  std::vector<Vec3> force(n);
  for (int it = 0; it < iterations; ++it) {
    for (Vec3& f : force) f = {};
    for (const Pair& b : find_pairs(box, p, 1.0)) {
      const double push = (1.0 - b.distance) / std::max(b.distance, 1e-9);
      force[b.i] = force[b.i] - push * b.separation;
      force[b.j] = force[b.j] + push * b.separation;
    }
    for (std::size_t i = 0; i < n; ++i) {
      Vec3& v = p[i];
      if (v.x < x0) force[i].x += x0 - v.x;
      if (v.x > x1) force[i].x -= v.x - x1;
      if (v.z < z0) force[i].z += z0 - v.z;
      if (v.z > z1) force[i].z -= v.z - z1;
      v = box.wrap(v + 0.25 * force[i]);
    }
  }
  return p;
}

namespace {

// Steepest descent on harmonic overlaps of unit spheres in a periodic box, centres kept in
// [z_lo, z_hi] (by default anywhere).
void remove_overlaps(const Box& box, Positions& p, int iterations,
                     double z_lo = -std::numeric_limits<double>::infinity(),
                     double z_hi = std::numeric_limits<double>::infinity()) {
  std::vector<Vec3> force(p.size());
  for (int it = 0; it < iterations; ++it) {
    for (Vec3& f : force) f = {};
    for (const Pair& b : find_pairs(box, p, 1.0)) {
      const double push = (1.0 - b.distance) / std::max(b.distance, 1e-9);
      force[b.i] = force[b.i] - push * b.separation;
      force[b.j] = force[b.j] + push * b.separation;
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec3 v = box.wrap(p[i] + 0.25 * force[i]);
      v.z = std::clamp(v.z, z_lo, z_hi);
      p[i] = v;
    }
  }
}

}  // namespace

Positions stratified_fluid(std::mt19937_64& rng, const Box& box,
                           const std::function<double(double)>& phi_of_z, int iterations) {
  constexpr double kSlab = 0.5, kSphere = 3.14159265358979 / 6.0;
  const double lz = box.length[2], z_lo = 0.5, z_hi = lz - 0.5;
  Positions p;
  for (double z0 = z_lo; z0 < z_hi; z0 += kSlab) {
    const double z1 = std::min(z0 + kSlab, z_hi);
    const double volume = box.length[0] * box.length[1] * (z1 - z0);
    const auto n = static_cast<std::size_t>(phi_of_z(0.5 * (z0 + z1)) * volume / kSphere);
    const Positions slab = uniform_points(rng, n, 0.0, box.length[0], box.length[1], z0, z1);
    p.insert(p.end(), slab.begin(), slab.end());
  }
  remove_overlaps(box, p, iterations, z_lo, z_hi);
  return p;
}

Configuration distorted(Configuration c, double spacing, double strain, double noise,
                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 stretch{spacing * (1.0 + strain), spacing, spacing};
  for (int k = 0; k < 3; ++k) c.box.length[k] *= stretch[k];
  for (Vec3& v : c.positions) {
    Vec3 moved{v.x * stretch.x, v.y * stretch.y, v.z * stretch.z};
    if (noise > 0.0) moved = moved + noise * Vec3{g(rng), g(rng), g(rng)};
    v = c.box.wrap(moved);
  }
  return c;
}

Configuration polycrystal(double edge, int n_grains, std::uint64_t seed, int relax_iterations) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Configuration c;
  c.box.length = {edge, edge, edge};
  c.box.periodic = {true, true, true};
  std::vector<Vec3> centres;
  for (int g = 0; g < n_grains; ++g)
    centres.push_back({edge * u(rng), edge * u(rng), edge * u(rng)});
  auto nearest_centre = [&](Vec3 p) {
    int best = 0;
    double best_d2 = 1e300;
    for (int g = 0; g < n_grains; ++g) {
      const Vec3 d = c.box.minimum_image(p - centres[g]);
      if (dot(d, d) < best_d2) best_d2 = dot(d, d), best = g;
    }
    return best;
  };
  // A lattice block around each centre large enough to cover its Voronoi cell.
  const Configuration cell = fcc(1);
  const double a = std::sqrt(2.0);
  const int reach = static_cast<int>(std::ceil(0.5 * edge / a)) + 1;
  Positions candidates;
  for (int g = 0; g < n_grains; ++g) {
    const auto rot = random_rotation(rng);
    for (int k = -reach; k <= reach; ++k)
      for (int j = -reach; j <= reach; ++j)
        for (int i = -reach; i <= reach; ++i)
          for (const Vec3& b : cell.positions) {
            const Vec3 offset = rotate(rot, a * Vec3{double(i), double(j), double(k)} + b);
            if (std::abs(offset.x) > 0.5 * edge || std::abs(offset.y) > 0.5 * edge ||
                std::abs(offset.z) > 0.5 * edge) {
              continue;  // another image of the block covers it
            }
            const Vec3 p = c.box.wrap(centres[g] + offset);
            if (nearest_centre(p) == g) candidates.push_back(p);
          }
  }
  // Drop points that overlap grains placed before them (cell list via find_pairs).
  std::vector<std::uint8_t> dropped(candidates.size(), 0);
  for (const Pair& b : find_pairs(c.box, candidates, 0.85)) {
    if (!dropped[b.i]) dropped[b.j] = 1;
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!dropped[i]) c.positions.push_back(candidates[i]);
  }
  remove_overlaps(c.box, c.positions, relax_iterations);
  return c;
}

Configuration random_packing(std::size_t n, double phi, std::uint64_t seed, int iterations) {
  const double kPi = 3.14159265358979323846;
  const double edge = std::cbrt(n * kPi / 6.0 / phi);
  Configuration c;
  c.box.length = {edge, edge, edge};
  c.box.periodic = {true, true, true};
  std::mt19937_64 rng(seed);
  c.positions = uniform_points(rng, n, 0.0, edge, edge, 0.0, edge);
  for (Vec3& v : c.positions) v = c.box.wrap(v);
  remove_overlaps(c.box, c.positions, iterations);
  return c;
}

void write_h5md(const H5mdFile& f) {
  using h5::Handle;
  // Strings null-terminated, except the boundary: null-padded, exactly as wide as the longest,
  // as the simulator writes it ("periodic" without a terminator).
  const auto terminated = h5::StringType::terminated;
  const Handle file = h5::create_file(f.path);
  if (f.write_h5md_group) {
    const Handle h = h5::create_group(file, "h5md");
    h5::write_attribute(h, "version", std::vector<int>{1, 1});
    const Handle author = h5::create_group(h, "author");
    h5::write_attribute(author, "name", "test", terminated);
    const Handle creator = h5::create_group(h, "creator");
    h5::write_attribute(creator, "name", "analysis-test", terminated);
    h5::write_attribute(creator, "version", "0", terminated);
  }
  const std::size_t nf = f.frames.size();
  const std::size_t n = nf > 0 ? f.frames[0].size() : 0;
  {
    const Handle particles = h5::create_group(file, "particles");
    const Handle all = h5::create_group(particles, "all");
    const Handle box = h5::create_group(all, "box");
    h5::write_attribute(box, "dimension", 3);
    std::vector<std::string> boundary;
    for (int k = 0; k < 3; ++k) boundary.push_back(f.box.periodic[k] ? "periodic" : "none");
    h5::write_attribute(box, "boundary", boundary, h5::StringType::padded);
    std::vector<std::int64_t> steps(nf);
    std::vector<double> times(nf);
    for (std::size_t k = 0; k < nf; ++k) {
      steps[k] = static_cast<std::int64_t>(k) * 1000;
      times[k] = k * 1e-3;
    }
    const std::vector<double> edges = {f.box.length[0] * f.diameter, f.box.length[1] * f.diameter,
                                       f.box.length[2] * f.diameter};
    if (f.time_dependent_box) {
      const Handle e = h5::create_group(box, "edges");
      std::vector<double> v;
      for (std::size_t k = 0; k < nf; ++k) v.insert(v.end(), edges.begin(), edges.end());
      h5::write_dataset(e, "step", steps);
      h5::write_dataset(e, "time", times);
      h5::write_dataset(e, "value", v, {nf, 3});
    } else {
      h5::write_dataset(box, "edges", edges);
    }
    const Handle position = h5::create_group(all, "position");
    h5::write_dataset(position, "step", steps);
    h5::write_dataset(position, "time", times);
    if (f.write_position_value) {
      std::vector<double> v;
      for (const Positions& frame : f.frames) {
        for (const Vec3& p : frame) {
          v.push_back(p.x * f.diameter);
          v.push_back(p.y * f.diameter);
          v.push_back(p.z * f.diameter);
        }
      }
      h5::write_dataset(position, "value", v, {nf, n, 3});
    }
  }
  const Handle parameters = h5::create_group(file, "parameters");
  h5::write_attribute(parameters, "scene_hash", f.scene_hash, terminated);
  h5::write_attribute(parameters, "scene", "[particles]\n", terminated);
  const Handle derived = h5::create_group(parameters, "derived");
  if (f.write_diameter) h5::write_attribute(derived, "diameter", f.diameter);
  h5::write_attribute(derived, "N", static_cast<double>(n));
  h5::write_attribute(derived, "amplitude_d", 0.5);
}

}  // namespace vdwgran::analysis::test
