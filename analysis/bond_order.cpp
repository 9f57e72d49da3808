#include "analysis/bond_order.hpp"

#include <cmath>

#include "analysis/spherical_harmonics.hpp"

namespace vdwgran::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;

// sum_{m=-l..l} a_m conj(b_m) from the m >= 0 halves, using Y_{l,-m} = (-1)^m conj(Y_lm).
double full_product(const std::complex<double>* a, const std::complex<double>* b, int l) {
  double s = (a[0] * std::conj(b[0])).real();
  for (int m = 1; m <= l; ++m) s += 2.0 * (a[m] * std::conj(b[m])).real();
  return s;
}
}  // namespace

std::vector<int> coordination(std::size_t n_particles, const std::vector<Pair>& bonds) {
  std::vector<int> z(n_particles, 0);
  for (const Pair& b : bonds) {
    ++z[b.i];
    ++z[b.j];
  }
  return z;
}

BondOrder bond_order(std::size_t n_particles, const std::vector<Pair>& bonds, int l) {
  BondOrder out;
  out.l = l;
  const int w = l + 1;
  out.q_lm.assign(n_particles * w, {0.0, 0.0});
  out.q.assign(n_particles, 0.0);
  const std::vector<int> z = coordination(n_particles, bonds);

  // Y_lm(-r) = (-1)^l Y_lm(r): one evaluation per bond serves both ends. Bonds sorted by
  // (i, j) reach particle k first as the j of (i, k), i < k ascending, then as the i of
  // (k, j), j ascending: neighbours in index order.
  SphericalHarmonics harmonics(l);
  std::vector<std::complex<double>> y(w);
  const double parity = (l % 2 == 0) ? 1.0 : -1.0;
  for (const Pair& b : bonds) {
    harmonics.evaluate(b.separation, y.data());
    std::complex<double>* qi = &out.q_lm[b.i * w];
    std::complex<double>* qj = &out.q_lm[b.j * w];
    for (int m = 0; m < w; ++m) {
      qi[m] += y[m];
      qj[m] += parity * y[m];
    }
  }
  for (std::size_t k = 0; k < n_particles; ++k) {
    if (z[k] == 0) continue;
    std::complex<double>* qk = &out.q_lm[k * w];
    for (int m = 0; m < w; ++m) qk[m] /= double(z[k]);
    const double sum = full_product(qk, qk, l);
    out.q[k] = std::sqrt(4.0 * kPi / (2.0 * l + 1.0) * sum);
  }
  return out;
}

double normalised_bond_product(const BondOrder& order, std::size_t i, std::size_t j) {
  const std::complex<double>* a = order.qlm_of(i);
  const std::complex<double>* b = order.qlm_of(j);
  const double na = full_product(a, a, order.l), nb = full_product(b, b, order.l);
  if (!(na > 0.0) || !(nb > 0.0)) return 0.0;
  return full_product(a, b, order.l) / std::sqrt(na * nb);
}

SolidBonds solid_bonds(const BondOrder& order, const std::vector<Pair>& bonds, double threshold,
                       int min_solid_bonds) {
  const std::size_t n = order.q.size();
  SolidBonds out;
  out.count.assign(n, 0);
  out.is_solid.assign(bonds.size(), 0);
  out.crystalline.assign(n, 0);
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (normalised_bond_product(order, bonds[k].i, bonds[k].j) > threshold) {
      out.is_solid[k] = 1;
      ++out.count[bonds[k].i];
      ++out.count[bonds[k].j];
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.crystalline[i] = out.count[i] >= min_solid_bonds;
  return out;
}

}  // namespace vdwgran::analysis
