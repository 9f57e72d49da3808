// The phase label of one frame, by the rules of analysis/README.md (PHYSICS.md "Phases
// [choice]": the paper gives no thresholds, so every number here is recorded in the output).
#pragma once
#include <string>

namespace vdwgran::analysis {

struct PhaseThresholds {
  double local_radius_d = 1.8;            // probe radius of the local filling fraction
  double dense_local_phi = 0.30;          // a particle is dense at phi_loc >= this
  double profile_bin_d = 2.0;             // x-profile bin width (Lx/width rounded)
  double plug_fraction = 0.10;            // the plug (largest dense cluster) holds >= this of N
  double density_contrast = 2.0;          // plug mean phi_loc / mean phi_loc of the rest
  double cluster_fraction = 0.90;         // largest contact cluster / N for "cluster"
  double pc_crystalline_fraction = 0.30;  // crystalline share of the plug for PC (else RCP)
  double liquid_local_phi = 0.18;         // mean phi_loc for "liquid" (else gas)
  double solid_bond_threshold = 0.7;      // ten Wolde-Frenkel d6 > this
  int min_solid_bonds = 7;                // crystalline with >= this many solid bonds
};

// What the rules look at, measured on one frame.
struct PhaseEvidence {
  double largest_cluster_fraction = 0.0;        // largest contact cluster (bonds within r_c) / N
  bool largest_cluster_spans_x = false;         // it wraps around the periodic x direction
  double plug_fraction = 0.0;                   // largest dense cluster / N
  bool plug_spans_x = false;                    // the plug wraps around the periodic x direction
  double plug_local_phi = 0.0;                  // mean phi_loc in the plug
  double rest_local_phi = 0.0;                  // mean phi_loc outside it (0 if none is)
  double plug_crystalline_fraction = 0.0;       // crystalline share of the plug
  double mean_local_phi = 0.0;                  // over all particles
  double profile_max = 0.0, profile_min = 0.0;  // of the x-profile bins (recorded, not a rule)
};

struct PhaseDecision {
  std::string label;   // cluster | RCP-gas | PC-gas | homogeneous-gas | liquid
  std::string reason;  // the rule that fired, with the numbers
};

// 1. cluster:   largest_cluster_fraction >= cluster_fraction and it spans x;
// 2. coexistence: plug_fraction >= plug_fraction, plug_local_phi >= density_contrast x
//      rest_local_phi (a plug and a fluid around it much thinner than itself), and the plug
//      does not wrap around x (the gas lies beside it along x: a dense layer between two hot
//      wall layers that runs the whole length of the box is a stratified fluid, not a plug);
//      then PC-gas if plug_crystalline_fraction >= pc_crystalline_fraction, else RCP-gas;
// 3. homogeneous: liquid if mean_local_phi >= liquid_local_phi, else homogeneous-gas.
PhaseDecision classify_phase(const PhaseEvidence& evidence, const PhaseThresholds& thresholds);

bool is_phase_label(const std::string& label);

}  // namespace vdwgran::analysis
