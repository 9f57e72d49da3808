// Steinhardt bond-orientational order per particle, Eq. (7), and ten Wolde-Frenkel solid
// bonds.
//
//   q_lm(i) = (1/N_b(i)) sum_j Y_lm(r_ij),   q_l(i) = [4 pi/(2l+1) sum_m |q_lm(i)|^2]^{1/2}
// over the N_b(i) neighbours within r_c. q_l = 0 for N_b = 0 (PHYSICS.md); q_l = 1 for N_b = 1.
//
// Solid bonds (P. R. ten Wolde, M. J. Ruiz-Montero, D. Frenkel, J. Chem. Phys. 104, 9932
// (1996)): a neighbour pair is solid when the normalised product
//   d_l(i,j) = Re sum_m q_lm(i) conj(q_lm(j)) / (|q_l(i)| |q_l(j)|) > threshold
// and a particle is crystalline with at least min_solid_bonds solid bonds.
#pragma once
#include <complex>
#include <cstdint>
#include <vector>

#include "analysis/neighbors.hpp"

namespace vdwgran::analysis {

struct BondOrder {
  int l = 6;
  std::vector<double> q;                   // q_l per particle
  std::vector<std::complex<double>> q_lm;  // [N][l+1], m = 0..l
  const std::complex<double>* qlm_of(std::size_t i) const { return &q_lm[i * (l + 1)]; }
};

// Number of neighbours of every particle in bonds (pairs within r_c).
std::vector<int> coordination(std::size_t n_particles, const std::vector<Pair>& bonds);

// q_l of every particle from bonds sorted by (i, j). Each particle sums its neighbours in
// increasing index order, so the result does not depend on how the bonds were found.
BondOrder bond_order(std::size_t n_particles, const std::vector<Pair>& bonds, int l);

// d_l(i,j) of one bond; 0 where either particle has no neighbours.
double normalised_bond_product(const BondOrder& order, std::size_t i, std::size_t j);

struct SolidBonds {
  std::vector<int> count;              // solid bonds per particle
  std::vector<std::uint8_t> is_solid;  // per bond in the input list
  std::vector<std::uint8_t> crystalline;
};

SolidBonds solid_bonds(const BondOrder& order, const std::vector<Pair>& bonds, double threshold,
                       int min_solid_bonds);

}  // namespace vdwgran::analysis
