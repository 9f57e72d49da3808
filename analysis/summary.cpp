#include "analysis/summary.hpp"

#include <cstdint>

#include "analysis/frame_metrics.hpp"

namespace vdwgran::analysis {

using nlohmann::json;

namespace {

json thresholds_json(const AnalysisOptions& o) {
  const PhaseThresholds& t = o.phase;
  return json{{"rc_d", o.rc_d},
              {"solid_rc_d", o.solid_rc_d},
              {"nucleus_size", o.nucleus_size},
              {"local_radius_d", t.local_radius_d},
              {"dense_local_phi", t.dense_local_phi},
              {"profile_bin_d", t.profile_bin_d},
              {"plug_fraction", t.plug_fraction},
              {"density_contrast", t.density_contrast},
              {"cluster_fraction", t.cluster_fraction},
              {"pc_crystalline_fraction", t.pc_crystalline_fraction},
              {"liquid_local_phi", t.liquid_local_phi},
              {"solid_bond_threshold", t.solid_bond_threshold},
              {"min_solid_bonds", t.min_solid_bonds}};
}

const char* kRules =
    "per frame, in order: cluster if the largest contact cluster (bonds < rc_d) holds >= "
    "cluster_fraction of the particles and wraps around x; else coexistence if the plug (the "
    "largest cluster of dense particles, local phi >= dense_local_phi, joined by pairs < "
    "solid_rc_d) holds >= plug_fraction of the particles and its mean local phi is >= "
    "density_contrast times the mean local phi of the particles outside it (none outside: a "
    "gas) and it does not wrap around x (the gas beside it along x), then "
    "PC-gas if the crystalline fraction of the plug is >= pc_crystalline_fraction, else "
    "RCP-gas; else liquid if the mean local phi >= liquid_local_phi, else homogeneous-gas. "
    "Crystalline: >= min_solid_bonds neighbours within solid_rc_d with normalised q6.q6* > "
    "solid_bond_threshold (q6m over the neighbours within solid_rc_d). The run's label is the "
    "most frequent frame label (ties: the one seen last).";

}  // namespace

json summary_json(const AnalysisReport& r) {
  json frames_steps = json::array(), frames_times = json::array(), ts_phase = json::array();
  for (const FrameRecord& f : r.frames) {
    frames_steps.push_back(f.step);
    frames_times.push_back(f.time ? json(*f.time) : json(nullptr));
    ts_phase.push_back(f.phase.label);
  }
  json peaks = json::array(), peaks_detail = json::array(), peaks_all = json::array();
  for (const Peak& p : r.q6_peaks_dense) {
    peaks.push_back(p.position);
    peaks_detail.push_back({{"q6", p.position}, {"density", p.height}});
  }
  for (const Peak& p : r.q6_peaks_all) peaks_all.push_back(p.position);
  json z_values = json::array();
  for (int z = 0; z <= r.options.z_max; ++z) z_values.push_back(z);

  json j;
  j["schema"] = kSchemaVersion;
  j["creator"] = "vdwgran analyze";
  j["input"] = r.input_path;
  j["input_creator"] = r.creator;
  j["scene_hash"] = r.scene_hash ? json(*r.scene_hash) : json(nullptr);
  j["N"] = r.n_particles;
  j["diameter_m"] = r.diameter_m;
  j["diameter_source"] = r.diameter_source;
  j["lengths"] = "in units of the particle diameter d";
  j["box_d"] = {r.box.length[0], r.box.length[1], r.box.length[2]};
  j["boundary"] = {r.boundary[0], r.boundary[1], r.boundary[2]};
  j["parameters"] = r.derived;
  j["rc_d"] = r.options.rc_d;
  j["phase"] = r.phase;
  j["phase_counts"] = r.phase_counts;
  j["phase_rules"] = kRules;
  j["thresholds"] = thresholds_json(r.options);
  for (const FrameMetric& m : frame_metrics())
    if (m.mean) j[json::json_pointer(m.mean)] = r.mean.at(m.name);
  j["structure"]["method"] =
      "adaptive common-neighbour analysis (Stukowski 2012), share of all particles, frame "
      "average";
  j["nucleation"] = {
      {"size", r.options.nucleus_size},
      {"time", r.nucleation_time ? json(*r.nucleation_time) : json(nullptr)},
      {"frame", r.nucleation_frame ? json(*r.nucleation_frame) : json(nullptr)},
      {"step", r.nucleation_step ? json(*r.nucleation_step) : json(nullptr)},
      {"rule",
       "the first analysed frame whose largest solid cluster holds >= size particles; null "
       "if none does"},
      {"growth_rate_per_s", r.growth_rate_per_s ? json(*r.growth_rate_per_s) : json(nullptr)},
      {"growth_frames", r.growth_frames},
      {"growth_rule",
       "least-squares slope of the crystalline fraction of N against time over the analysed "
       "frames from the nucleation frame on; null with fewer than 3 such frames"}};
  j["q6_peaks"] = peaks;
  j["q6_peaks_detail"] = peaks_detail;
  j["q6_peaks_all"] = peaks_all;
  j["peak_finding"] = {{"of", "frame-averaged q6 density of the dense particles"},
                       {"gaussian_sigma_bins", r.options.peaks.smoothing_bins},
                       {"min_relative_height", r.options.peaks.min_relative_height}};
  j["frames"] = {{"first", r.first},
                 {"last", r.last},
                 {"stride", r.stride},
                 {"count", r.frames.size()},
                 {"in_file", r.n_frames_in_file},
                 {"average",
                  {{"first", r.average_first},
                   {"last", r.average_last},
                   {"count", r.average_count},
                   {"contents",
                    "the analysed frames whose averages make the run's result: phase, "
                    "fractions, means, histograms, g(r), q6 peaks; time_series and nucleation "
                    "cover every analysed frame"}}},
                 {"steps", frames_steps},
                 {"times", frames_times}};
  j["histograms"] = {{"q_edges", bin_edges(r.options.q_bins, 0.0, 1.0)},
                     {"q6", r.q6},
                     {"q6_dense", r.q6_dense},
                     {"q4", r.q4},
                     {"q4_dense", r.q4_dense},
                     {"z_values", z_values},
                     {"z", r.z},
                     {"z_dense", r.z_dense},
                     {"z_crystalline", r.z_crystalline},
                     {"contents",
                      "frame-averaged probability densities; q bins on [0,1] "
                      "(last bin closed), Z one bin per integer (last bin "
                      "collects Z >= z_max)"}};
  j["rdf"] = {{"normalisation", r.rdf.normalisation},
              {"volume_d3", r.rdf.volume},
              {"slab_thickness_d", r.rdf.slab_thickness},
              {"dr_d", r.options.rdf_dr_d},
              {"r_max_d", r.rdf_r_max_used},
              {"r_d", r.rdf.r_mid},
              {"g", r.rdf.g}};
  j["x_profile"] = {
      {"bin_centres_d", r.x_bin_centres_d},
      {"bin_width_d", r.x_bin_centres_d.empty() ? 0.0 : r.box.length[0] / r.x_bin_centres_d.size()},
      {"phi", r.x_profile},
      {"phi_centred", r.x_profile_centred},
      {"contents",
       "filling fraction per x bin (full Ly x Lz cross section), "
       "frame average; phi_centred rolls each frame so its densest "
       "region is in the middle bin first"}};
  json& series = j["time_series"];
  series["step"] = frames_steps;
  series["time"] = frames_times;
  series["phase"] = ts_phase;
  for (const FrameMetric& m : frame_metrics()) {
    if (!m.series) continue;
    json values = json::array();
    for (const FrameRecord& f : r.frames) {
      const double v = m.of(f);
      values.push_back(m.kind == kCount ? json(static_cast<std::int64_t>(v)) : json(v));
    }
    series[m.series] = values;
  }
  return j;
}

}  // namespace vdwgran::analysis
