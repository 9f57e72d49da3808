// The phase label of one frame, by the rules of analysis/README.md (PHYSICS.md "Phases
// [choice]": the paper gives no thresholds, so every number here is recorded in the output).
#pragma once
#include <string>

namespace vdwgran::analysis {

struct PhaseThresholds {
  double local_radius_d = 1.8;            // probe radius of the local filling fraction
  double dense_local_phi = 0.30;          // a particle is dense at phi_loc >= this
  double profile_bin_d = 2.0;             // x-profile bin width (Lx/width rounded)
  double plug_phi = 0.30;                 // an x bin is plug at phi >= this
  double gas_phi = 0.15;                  // an x bin is gas at phi <= this
  double cluster_fraction = 0.90;         // largest contact cluster / N for "cluster"
  double pc_crystalline_fraction = 0.30;  // crystalline / dense for PC (else RCP)
  double liquid_local_phi = 0.18;         // mean phi_loc for "liquid" (else gas)
  double solid_bond_threshold = 0.7;      // ten Wolde-Frenkel d6 > this
  int min_solid_bonds = 7;                // crystalline with >= this many solid bonds
};

// What the rules look at, measured on one frame.
struct PhaseEvidence {
  double largest_cluster_fraction = 0.0;        // largest contact cluster (bonds within r_c) / N
  bool largest_cluster_spans_x = false;         // it wraps around the periodic x direction
  double profile_max = 0.0, profile_min = 0.0;  // of the x-profile bins
  double dense_crystalline_fraction = 0.0;      // crystalline among dense particles
  double mean_local_phi = 0.0;                  // over all particles
};

struct PhaseDecision {
  std::string label;   // cluster | RCP-gas | PC-gas | homogeneous-gas | liquid
  std::string reason;  // the rule that fired, with the numbers
};

// 1. cluster:   largest_cluster_fraction >= cluster_fraction and it spans x;
// 2. coexistence: profile_max >= plug_phi and profile_min <= gas_phi; then
//      PC-gas if dense_crystalline_fraction >= pc_crystalline_fraction, else RCP-gas;
// 3. homogeneous: liquid if mean_local_phi >= liquid_local_phi, else homogeneous-gas.
PhaseDecision classify_phase(const PhaseEvidence& evidence, const PhaseThresholds& thresholds);

bool is_phase_label(const std::string& label);

}  // namespace vdwgran::analysis
