#include "analysis/cna.hpp"

#include <algorithm>
#include <cmath>

namespace vdwgran::analysis {

namespace {

using Mask = std::uint32_t;  // one bit per neighbour (at most 14)

int popcount(Mask m) { return __builtin_popcount(m); }
int lowest_bit(Mask m) { return __builtin_ctz(m); }  // m != 0

struct Signature {
  int common = 0, bonds = 0, chain = 0;
};

// Bonds among the neighbours: bit b of bonded[a] when |r_a - r_b| < cutoff.
void neighbour_bonds(const NeighbourLists::Neighbour* nb, int m, double cutoff2, Mask* bonded) {
  for (int a = 0; a < m; ++a) bonded[a] = 0;
  for (int a = 0; a < m; ++a) {
    for (int b = a + 1; b < m; ++b) {
      const Vec3 d = nb[b].separation - nb[a].separation;
      if (dot(d, d) <= cutoff2) {
        bonded[a] |= Mask(1) << b;
        bonded[b] |= Mask(1) << a;
      }
    }
  }
}

// The signature of the pair (particle, neighbour a): the neighbours bonded to a are the
// common neighbours; count the bonds among them and the bonds of their largest connected
// group (OVITO's "longest chain").
Signature signature(const Mask* bonded, int a) {
  Signature s;
  const Mask common = bonded[a];
  s.common = popcount(common);
  for (Mask rest = common; rest != 0; rest &= rest - 1) {
    const int b = lowest_bit(rest);
    s.bonds += popcount(bonded[b] & common);
  }
  s.bonds /= 2;
  Mask unvisited = common;
  while (unvisited != 0) {
    Mask group = unvisited & (~unvisited + 1), frontier = group;
    while (frontier != 0) {
      Mask next = 0;
      for (Mask f = frontier; f != 0; f &= f - 1) next |= bonded[lowest_bit(f)] & common;
      frontier = next & ~group;
      group |= next;
    }
    unvisited &= ~group;
    int bonds = 0;
    for (Mask g = group; g != 0; g &= g - 1) {
      bonds += popcount(bonded[lowest_bit(g)] & group);
    }
    s.chain = std::max(s.chain, bonds / 2);
  }
  return s;
}

bool is(const Signature& s, int common, int bonds, int chain) {
  return s.common == common && s.bonds == bonds && s.chain == chain;
}

Structure close_packed_or_icosahedral(const NeighbourLists::Neighbour* nb) {
  double mean = 0.0;
  for (int a = 0; a < 12; ++a) mean += std::sqrt(nb[a].distance_squared);
  const double cutoff = mean / 12.0 * (1.0 + std::sqrt(2.0)) / 2.0;
  Mask bonded[12];
  neighbour_bonds(nb, 12, cutoff * cutoff, bonded);
  int n421 = 0, n422 = 0, n555 = 0;
  for (int a = 0; a < 12; ++a) {
    const Signature s = signature(bonded, a);
    if (is(s, 4, 2, 1)) {
      ++n421;
    } else if (is(s, 4, 2, 2)) {
      ++n422;
    } else if (is(s, 5, 5, 5)) {
      ++n555;
    } else {
      return Structure::kOther;
    }
  }
  if (n421 == 12) return Structure::kFcc;
  if (n421 == 6 && n422 == 6) return Structure::kHcp;
  if (n555 == 12) return Structure::kIco;
  return Structure::kOther;
}

Structure body_centred(const NeighbourLists::Neighbour* nb) {
  double mean = 0.0;
  for (int a = 0; a < 8; ++a) mean += std::sqrt(nb[a].distance_squared / 0.75);
  for (int a = 8; a < 14; ++a) mean += std::sqrt(nb[a].distance_squared);
  const double cutoff = mean / 14.0 * (1.0 + std::sqrt(2.0)) / 2.0;
  Mask bonded[14];
  neighbour_bonds(nb, 14, cutoff * cutoff, bonded);
  int n444 = 0, n666 = 0;
  for (int a = 0; a < 14; ++a) {
    const Signature s = signature(bonded, a);
    if (is(s, 4, 4, 4)) {
      ++n444;
    } else if (is(s, 6, 6, 6)) {
      ++n666;
    } else {
      return Structure::kOther;
    }
  }
  return n444 == 6 && n666 == 8 ? Structure::kBcc : Structure::kOther;
}

}  // namespace

std::vector<std::uint8_t> adaptive_cna(const NeighbourLists& neighbours) {
  const std::size_t n = neighbours.size();
  std::vector<std::uint8_t> out(n, static_cast<std::uint8_t>(Structure::kOther));
  for (std::size_t i = 0; i < n; ++i) {
    const int m = neighbours.count(i);
    Structure s = Structure::kOther;
    if (m >= 12) s = close_packed_or_icosahedral(neighbours.of(i));
    if (s == Structure::kOther && m >= 14) s = body_centred(neighbours.of(i));
    out[i] = static_cast<std::uint8_t>(s);
  }
  return out;
}

std::array<double, kStructureCount> structure_fractions(const std::vector<std::uint8_t>& s) {
  std::array<double, kStructureCount> f{};
  for (std::uint8_t v : s) f[v] += 1.0;
  if (!s.empty()) {
    for (double& x : f) x /= double(s.size());
  }
  return f;
}

}  // namespace vdwgran::analysis
