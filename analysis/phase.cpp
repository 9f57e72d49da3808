#include "analysis/phase.hpp"

#include <cstdio>

namespace vdwgran::analysis {

namespace {
std::string format(const char* pattern, double a, double b) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, pattern, a, b);
  return buffer;
}
}  // namespace

PhaseDecision classify_phase(const PhaseEvidence& e, const PhaseThresholds& t) {
  if (e.largest_cluster_fraction >= t.cluster_fraction && e.largest_cluster_spans_x) {
    return {"cluster", format("largest contact cluster holds %.4f >= %.4f of the particles and "
                              "spans x",
                              e.largest_cluster_fraction, t.cluster_fraction)};
  }
  const bool plug = e.plug_fraction >= t.plug_fraction;
  const bool gas = e.plug_local_phi >= t.density_contrast * e.rest_local_phi;
  const bool beside = !e.plug_spans_x;
  const std::string parts =
      format(plug ? "plug (largest dense cluster) holds %.4f >= %.4f of N"
                  : "plug (largest dense cluster) holds %.4f < %.4f of N",
             e.plug_fraction, t.plug_fraction) +
      format(gas ? ", its mean local phi %.4f >= %.4f" : ", its mean local phi %.4f < %.4f",
             e.plug_local_phi, t.density_contrast) +
      format(" x %.4f outside it", e.rest_local_phi, 0.0) +
      (beside ? ", it leaves x room for the gas" : ", it wraps around x (a stratified fluid)");
  if (plug && gas && beside) {
    if (e.plug_crystalline_fraction >= t.pc_crystalline_fraction) {
      return {"PC-gas", parts + format("; crystalline fraction of the plug %.4f >= %.4f",
                                       e.plug_crystalline_fraction, t.pc_crystalline_fraction)};
    }
    return {"RCP-gas", parts + format("; crystalline fraction of the plug %.4f < %.4f",
                                      e.plug_crystalline_fraction, t.pc_crystalline_fraction)};
  }
  const std::string flat = "no coexistence: " + parts;
  if (e.mean_local_phi >= t.liquid_local_phi) {
    return {"liquid",
            flat + format("; mean local phi %.4f >= %.4f", e.mean_local_phi, t.liquid_local_phi)};
  }
  return {"homogeneous-gas",
          flat + format("; mean local phi %.4f < %.4f", e.mean_local_phi, t.liquid_local_phi)};
}

bool is_phase_label(const std::string& label) {
  return label == "cluster" || label == "RCP-gas" || label == "PC-gas" ||
         label == "homogeneous-gas" || label == "liquid";
}

}  // namespace vdwgran::analysis
