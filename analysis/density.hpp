// Where the particles are: the filling-fraction profile along x and a coarse-grained local
// filling fraction per particle.
#pragma once
#include <vector>

#include "analysis/geometry.hpp"

namespace vdwgran::analysis {

// Filling fraction in n_bins equal slices of the box along x, each the full Ly x Lz cross
// section: phi_b = N_b (pi/6) / (dx Ly Lz) (lengths in d, so a particle's volume is pi/6).
std::vector<double> x_profile(const Box& box, const Positions& positions, int n_bins);

// Number of x bins for a requested bin width (at least 1, Lx/width rounded).
int x_profile_bins(const Box& box, double bin_width);

// Fraction of a sphere of radius R centred at height z that lies inside the slab [lo, hi]
// (z is clamped into the slab first): 1 minus the two caps cut off by the planes.
double sphere_fraction_in_slab(double z, double radius, double lo, double hi);

// Local filling fraction of each particle from the n_i other centres within R:
//   phi_loc(i) = (1 + n_i) (pi/6) / (f_i (4 pi/3) R^3) = (1 + n_i) / (8 f_i R^3),
// f_i the fraction of the probe sphere inside the slab the centres can reach,
// [1/2, L - 1/2] along the walled direction (f_i = 1 if there is none).
std::vector<double> local_filling_fraction(const Box& box, const Positions& positions,
                                           const std::vector<int>& neighbours_within_radius,
                                           double radius);

}  // namespace vdwgran::analysis
