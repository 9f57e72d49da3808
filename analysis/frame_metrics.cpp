#include "analysis/frame_metrics.hpp"

namespace vdwgran::analysis {

namespace {

double structure_fraction(const FrameRecord& f, Structure s) {
  return f.metrics.structure_fractions[int(s)];
}

}  // namespace

const std::vector<FrameMetric>& frame_metrics() {
  using F = const FrameRecord&;
  // name, description, value, kind, time_series key, summary.json mean, /average attribute.
  // Where a dataset and its keys in summary.json are spelled differently (mean_z, mean_Z), both
  // spellings are kept: each is part of its file's layout (analysis/README.md).
  static const std::vector<FrameMetric> table = {
      {"dense_fraction", "dense particles / N", [](F f) { return f.metrics.dense_fraction; }, kReal,
       "dense_fraction", "/dense_fraction", false},
      {"crystalline_fraction", "crystalline particles / N",
       [](F f) { return f.metrics.crystalline_fraction; }, kReal, "crystalline_fraction",
       "/crystalline_fraction/overall", false},
      {"dense_crystalline_fraction", "crystalline among the dense / dense",
       [](F f) { return f.metrics.dense_crystalline_fraction; }, kReal,
       "dense_crystalline_fraction", "/crystalline_fraction/dense", false},
      {"mean_z", "mean number of neighbours within rc_d", [](F f) { return f.metrics.mean_z; },
       kReal, "mean_Z", "/mean_Z", false},
      {"mean_z_dense", "mean Z of the dense particles", [](F f) { return f.metrics.mean_z_dense; },
       kReal, "mean_Z_dense", "/mean_Z_dense", false},
      {"mean_z_crystalline", "mean Z of the crystalline particles",
       [](F f) { return f.metrics.mean_z_crystalline; }, kReal, "mean_Z_crystalline",
       "/mean_Z_crystalline", false},
      {"mean_q6", "mean q6", [](F f) { return f.metrics.mean_q6; }, kReal, nullptr, "/mean_q6",
       false},
      {"mean_q6_dense", "mean q6 of the dense particles",
       [](F f) { return f.metrics.mean_q6_dense; }, kReal, nullptr, "/mean_q6_dense", false},
      {"mean_local_phi", "mean local filling fraction",
       [](F f) { return f.metrics.mean_local_phi; }, kReal, "mean_local_phi", "/mean_local_phi",
       false},
      {"largest_cluster", "particles in the largest contact cluster",
       [](F f) { return double(f.metrics.largest_cluster); }, kCount, nullptr, nullptr, false},
      {"largest_solid_cluster", "particles in the largest solid cluster",
       [](F f) { return double(f.metrics.largest_solid_cluster); }, kCount, "largest_solid_cluster",
       nullptr, false},
      {"largest_dense_cluster", "particles in the plug, the largest dense cluster",
       [](F f) { return double(f.metrics.largest_dense_cluster); }, kCount, nullptr, nullptr,
       false},
      {"plug_crystalline_fraction", "crystalline in the plug / plug size",
       [](F f) { return f.metrics.plug_crystalline_fraction; }, kReal, "plug_crystalline_fraction",
       "/crystalline_fraction/plug", false},
      {"largest_solid_cluster_fraction", "largest solid cluster / N",
       [](F f) { return f.metrics.largest_solid_cluster_fraction; }, kReal,
       "largest_solid_cluster_fraction", "/largest_solid_cluster_fraction", false},
      {"plug_fraction", "plug / N", [](F f) { return f.evidence.plug_fraction; }, kReal,
       "plug_fraction", nullptr, false},
      {"plug_spans_x", "1 if the plug wraps around x, else 0",
       [](F f) { return f.evidence.plug_spans_x ? 1.0 : 0.0; }, kCount, "plug_spans_x", nullptr,
       false},
      {"plug_local_phi", "mean local phi in the plug",
       [](F f) { return f.evidence.plug_local_phi; }, kReal, "plug_local_phi", nullptr, false},
      {"rest_local_phi", "mean local phi outside the plug",
       [](F f) { return f.evidence.rest_local_phi; }, kReal, "rest_local_phi", nullptr, false},
      {"fcc_fraction", "a-CNA FCC / N", [](F f) { return structure_fraction(f, Structure::kFcc); },
       kReal, "fcc_fraction", "/structure/fcc", true},
      {"hcp_fraction", "a-CNA HCP / N", [](F f) { return structure_fraction(f, Structure::kHcp); },
       kReal, "hcp_fraction", "/structure/hcp", true},
      {"bcc_fraction", "a-CNA BCC / N", [](F f) { return structure_fraction(f, Structure::kBcc); },
       kReal, "bcc_fraction", "/structure/bcc", true},
      {"ico_fraction", "a-CNA icosahedral / N",
       [](F f) { return structure_fraction(f, Structure::kIco); }, kReal, "ico_fraction",
       "/structure/ico", true},
      {"other_fraction", "a-CNA other / N",
       [](F f) { return structure_fraction(f, Structure::kOther); }, kReal, nullptr,
       "/structure/other", true},
      {"largest_cluster_fraction", "largest contact cluster / N",
       [](F f) { return f.evidence.largest_cluster_fraction; }, kReal, "largest_cluster_fraction",
       nullptr, false},
      {"largest_cluster_spans_x", "1 if the largest contact cluster wraps around x, else 0",
       [](F f) { return f.evidence.largest_cluster_spans_x ? 1.0 : 0.0; }, kCount,
       "largest_cluster_spans_x", nullptr, false},
      {"profile_max", "densest bin of the x profile", [](F f) { return f.evidence.profile_max; },
       kReal, nullptr, nullptr, false},
      {"profile_min", "thinnest bin of the x profile", [](F f) { return f.evidence.profile_min; },
       kReal, nullptr, nullptr, false},
      {"seconds", "wall seconds of analyze_frame", [](F f) { return f.seconds; }, kReal, nullptr,
       nullptr, false},
  };
  return table;
}

}  // namespace vdwgran::analysis
