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
  if (e.profile_max >= t.plug_phi && e.profile_min <= t.gas_phi) {
    const std::string profile =
        format("x profile max %.4f >= plug %.4f", e.profile_max, t.plug_phi) +
        format(" and min %.4f <= gas %.4f", e.profile_min, t.gas_phi);
    if (e.dense_crystalline_fraction >= t.pc_crystalline_fraction) {
      return {"PC-gas", profile + format("; crystalline fraction of the dense part %.4f >= %.4f",
                                         e.dense_crystalline_fraction, t.pc_crystalline_fraction)};
    }
    return {"RCP-gas", profile + format("; crystalline fraction of the dense part %.4f < %.4f",
                                        e.dense_crystalline_fraction, t.pc_crystalline_fraction)};
  }
  const std::string flat =
      format("no plug and gas in the x profile (max %.4f, min %.4f)", e.profile_max, e.profile_min);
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
