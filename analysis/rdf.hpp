// Radial distribution function, Eq. (6):
//   g(r) = V/N^2 < sum_i sum_{j != i} delta(r - r_ij) >,
// histogrammed in shells [r_k, r_k + dr) and divided by the shell volume. With N(N-1)
// instead of N^2 an ideal gas gives exactly 1 in expectation (the two differ by 1/N).
//
// Walls: a shell around a particle near a wall reaches outside the slab, so the plain
// normalisation falls below 1 at large r. For points uniform in a slab of thickness H the
// fraction of a sphere of radius r <= H that lies inside the slab, averaged over the
// particle's height, is f(r) = 1 - r/(2H) (the sphere area between two planes is 2 pi r
// times their separation); averaged over a shell with weight r^2,
//   f_k = 1 - (3/(8H)) (r2^4 - r1^4)/(r2^3 - r1^3).
// Normalisations (recorded with the result):
//   "slab"            V = Lx Ly Lz, H = Lz: the walled slab [0, Lz]   (default)
//   "slab-accessible" V = Lx Ly (Lz - d), H = Lz - d: where centres can be, [d/2, Lz - d/2]
//   "none"            V = Lx Ly Lz, f = 1: Eq. (6) as printed
//   "periodic"        no walled direction (chosen automatically), f = 1
#pragma once
#include <string>
#include <vector>

#include "analysis/geometry.hpp"

namespace vdwgran::analysis {

enum class RdfNormalisation { kSlab, kSlabAccessible, kNone, kPeriodic };
std::string to_string(RdfNormalisation n);
// Throws std::invalid_argument for an unknown name.
RdfNormalisation rdf_normalisation_from_string(const std::string& name);

class RdfHistogram {
 public:
  RdfHistogram(double r_max, double dr);
  double r_max() const { return r_max_; }
  double dr() const { return dr_; }
  std::size_t bins() const { return counts_.size(); }

  // One unordered pair at distance r (ignored at r >= r_max).
  void add_pair(double r) {
    const std::size_t k = static_cast<std::size_t>(r / dr_);
    if (k < counts_.size()) counts_[k] += 1.0;
  }
  void add_frame() { ++frames_; }
  void merge(const RdfHistogram& other);

  const std::vector<double>& pair_counts() const { return counts_; }  // unordered, all frames
  int frames() const { return frames_; }

 private:
  double r_max_, dr_;
  std::vector<double> counts_;
  int frames_ = 0;
};

struct Rdf {
  std::string normalisation;
  double volume = 0.0, slab_thickness = 0.0;  // V and H used, in d^3 and d
  std::vector<double> r_lo, r_mid, g, edge_fraction;
  std::vector<double> cumulative_pairs;  // unordered pairs with r < r_hi, per frame
};

// Walled direction: the one non-periodic axis of box (RdfNormalisation::kPeriodic if none).
Rdf normalise_rdf(const RdfHistogram& histogram, const Box& box, std::size_t n_particles,
                  RdfNormalisation normalisation);

// Largest r_max the normalisation supports for this box (half the smallest periodic length,
// and the slab thickness).
double rdf_r_max_limit(const Box& box, RdfNormalisation normalisation);

}  // namespace vdwgran::analysis
