// Adaptive common-neighbour analysis (a-CNA): which crystal structure each particle sits in,
// from the topology of the bonds among its nearest neighbours rather than from q6 alone.
//
// A. Stukowski, Modelling Simul. Mater. Sci. Eng. 20, 045021 (2012), as implemented in OVITO
// (CommonNeighborAnalysisModifier, adaptive mode):
//  - the 12 nearest neighbours of a particle, local cutoff r_cut = (1 + sqrt 2)/2 times their
//    mean distance (between the FCC/HCP first shell at a and second at sqrt(2) a); two
//    neighbours are bonded when closer than r_cut. For each neighbour j the signature is
//    (number of common neighbours of the particle and j, bonds among them, bonds in the
//    largest connected group of those bonds): 12 x 421 is FCC, 6 x 421 + 6 x 422 HCP,
//    12 x 555 icosahedral;
//  - otherwise the 14 nearest, r_cut = (1 + sqrt 2)/2 times the mean of the 8 nearest
//    distances divided by sqrt(3)/2 and the next 6 (the BCC first shell at sqrt(3)/2 a and
//    second at a, both scaled to a): 6 x 444 + 8 x 666 is BCC;
//  - anything else, or fewer neighbours than needed in the lists, is other.
// Neighbours are ordered by distance, then index (NeighbourLists), so ties do not depend on
// the cell layout. The lists come from the solid-bond shell (1.35 d by default), which holds
// the 14 nearest of BCC (at 1 and 1.155 spacings) and the 12 of FCC and HCP for any spacing
// up to about 1.3 d.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "analysis/neighbors.hpp"

namespace vdwgran::analysis {

// Values stored per particle (analysis.h5 /last_frame/structure); OVITO's numbering.
enum class Structure : std::uint8_t { kOther = 0, kFcc = 1, kHcp = 2, kBcc = 3, kIco = 4 };
inline constexpr int kStructureCount = 5;
inline constexpr const char* kStructureLegend = "0 other, 1 FCC, 2 HCP, 3 BCC, 4 icosahedral";

// The structure of every particle from its neighbour lists (every pair within a radius).
std::vector<std::uint8_t> adaptive_cna(const NeighbourLists& neighbours);

// Share of each structure among all particles, indexed by Structure.
std::array<double, kStructureCount> structure_fractions(const std::vector<std::uint8_t>& s);

}  // namespace vdwgran::analysis
