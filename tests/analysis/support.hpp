// Configurations with known answers for the analysis tests: perfect lattices, rotations,
// random gases, a random dense packing, and a small H5MD writer (through h5/h5.hpp).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "analysis/geometry.hpp"

namespace vdwgran::analysis::test {

struct Configuration {
  Box box;
  Positions positions;
};

// Lattices with nearest-neighbour distance 1 (= d) in fully periodic boxes of n cells.
Configuration fcc(int n);                   // cubic cell a = sqrt(2), 4 atoms
Configuration hcp(int nx, int ny, int nz);  // ideal c/a = sqrt(8/3), orthorhombic 4-atom cell
Configuration bcc(int n);                   // a = 2/sqrt(3), 8 neighbours at 1
Configuration sc(int n);                    // a = 1

// The lattice scaled by spacing (nearest-neighbour distance, box included) and stretched by
// strain along x (x lengths times 1 + strain), then each point moved by a Gaussian of sd
// noise per coordinate (deterministic in seed), wrapped into the box.
Configuration distorted(Configuration c, double spacing, double strain, double noise,
                        std::uint64_t seed);

// Randomly oriented FCC grains in a periodic cubic box of edge L: n_grains random centres,
// each point of a grain's lattice (spacing 1, random rotation) kept where that grain's centre
// is the nearest (minimum image), then points closer than 0.85 to a kept one dropped and the
// rest relaxed by steepest descent on harmonic overlaps for relax_iterations.
Configuration polycrystal(double edge, int n_grains, std::uint64_t seed, int relax_iterations);

// A disordered packing at filling fraction phi in a periodic cubic box holding n spheres:
// uniform random points relaxed by steepest descent on harmonic overlaps.
Configuration random_packing(std::size_t n, double phi, std::uint64_t seed, int iterations);

// Rotation matrix from a uniformly random unit quaternion.
std::array<std::array<double, 3>, 3> random_rotation(std::mt19937_64& rng);
Vec3 rotate(const std::array<std::array<double, 3>, 3>& r, Vec3 v);

// Uniform random points (overlaps allowed) in [x0,x1) x [0,Ly) x [z0,z1].
Positions uniform_points(std::mt19937_64& rng, std::size_t n, double x0, double x1, double ly,
                         double z0, double z1);

// Random sequential addition: up to n points at least min_distance apart (minimum image in
// the box), in the region above; stops after max_tries.
Positions random_sequential(std::mt19937_64& rng, const Box& box, std::size_t n,
                            double min_distance, double x0, double x1, double z0, double z1,
                            const Positions& existing = {});

// A disordered dense packing: n random points in [x0,x1] x [0,Ly) x [z0,z1] relaxed by
// steepest descent on harmonic overlaps (pairs at distance < 1, and the region's faces).
Positions relaxed_random_packing(std::mt19937_64& rng, const Box& box, std::size_t n, double x0,
                                 double x1, double z0, double z1, int iterations);

// A fluid stratified between walls at z = 0 and Lz, the same all along x and y: in each slab
// of 0.5 d, phi_of_z(slab centre) x slab volume / (pi/6) uniform random points, relaxed by
// steepest descent on harmonic overlaps (pairs at distance < 1, centres kept in
// [0.5, Lz - 0.5]) for iterations.
Positions stratified_fluid(std::mt19937_64& rng, const Box& box,
                           const std::function<double(double)>& phi_of_z, int iterations);

// Writes an H5MD 1.1 file laid out as the simulator writes it (SI units: positions and
// edges are multiplied by diameter). frames: positions in d per frame.
struct H5mdFile {
  std::string path;
  Box box;
  std::vector<Positions> frames;
  double diameter = 70e-6;
  bool write_diameter = true;
  bool write_h5md_group = true;
  bool write_position_value = true;
  bool time_dependent_box = false;
  std::string scene_hash = "abc123";
};
void write_h5md(const H5mdFile& file);

}  // namespace vdwgran::analysis::test
