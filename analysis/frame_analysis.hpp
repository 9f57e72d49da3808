// Everything the analysis measures on one frame: neighbours within r_c, Z, q6 and q4,
// solid bonds within the solid-bond shell, a-CNA structures, clusters, local density, the x
// profile, per-frame histograms and the phase.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "analysis/bond_order.hpp"
#include "analysis/clusters.hpp"
#include "analysis/cna.hpp"
#include "analysis/geometry.hpp"
#include "analysis/histogram.hpp"
#include "analysis/phase.hpp"
#include "analysis/rdf.hpp"

namespace vdwgran::analysis {

struct AnalysisOptions {
  double rc_d = 1.01;  // neighbour radius for Z, q_l and contact clusters (paper: 1.01 d)
  // Shell of the solid-bond test (q6m vectors, d6, crystalline, solid and dense clusters)
  // and of the a-CNA neighbour search:
  // between the FCC first shell at 1 d and second at sqrt(2) d, near the first minimum of
  // g(r) of shaken plugs, so a loose or hot crystal keeps its 12 neighbours.
  double solid_rc_d = 1.35;
  int nucleus_size = 100;  // nucleation: the largest solid cluster reaches this many
  PhaseThresholds phase;
  double rdf_r_max_d = 5.0;
  double rdf_dr_d = 0.02;
  RdfNormalisation rdf_normalisation = RdfNormalisation::kSlab;
  int q_bins = 100;  // histograms of q6 and q4 on [0, 1]
  int z_max = 16;    // Z histogram bins 0..z_max (larger Z counted in the last bin)
  PeakOptions peaks;
};

struct FrameHistograms {
  std::vector<double> q6, q6_dense, q4, q4_dense;  // counts, q_bins each
  std::vector<double> z, z_dense, z_crystalline;   // counts, z_max + 1 each
  std::vector<double> x_profile;                   // filling fraction per x bin
};

struct FrameMetrics {
  double dense_fraction = 0.0;                                // dense / N
  double crystalline_fraction = 0.0;                          // crystalline / N
  double dense_crystalline_fraction = 0.0;                    // crystalline among dense / dense
  double plug_crystalline_fraction = 0.0;                     // crystalline in the plug / plug size
  double largest_solid_cluster_fraction = 0.0;                // largest solid cluster / N
  std::array<double, kStructureCount> structure_fractions{};  // a-CNA, indexed by Structure
  double mean_z = 0.0, mean_z_dense = 0.0, mean_z_crystalline = 0.0;
  double mean_q6 = 0.0, mean_q6_dense = 0.0;
  double mean_local_phi = 0.0;
  int largest_cluster = 0, largest_solid_cluster = 0;
  int largest_dense_cluster = 0;  // the plug
  int n_dense = 0, n_crystalline = 0;
};

struct FrameAnalysis {
  // Per particle.
  std::vector<int> z;
  std::vector<double> q6, q4;
  std::vector<int> solid_bonds;         // within solid_rc
  std::vector<std::uint8_t> structure;  // a-CNA, values of Structure
  std::vector<std::uint8_t> crystalline, dense;
  std::vector<double> local_phi;
  std::vector<int> cluster_label;        // contact clusters of all particles (bonds < r_c)
  std::vector<int> solid_cluster_label;  // crystalline particles joined by solid bonds
  std::vector<int> dense_cluster_label;  // dense particles joined by pairs < solid_rc
  FrameHistograms histograms;
  FrameMetrics metrics;
  PhaseEvidence evidence;
  PhaseDecision phase;
};

// positions in units of d, inside the box (periodic directions wrapped). If rdf is given,
// the pairs of this frame within its r_max are added to it.
FrameAnalysis analyze_frame(const Box& box, const Positions& positions,
                            const AnalysisOptions& options, RdfHistogram* rdf = nullptr);

}  // namespace vdwgran::analysis
