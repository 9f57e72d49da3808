#include "app/analyze_command.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "analysis/analyze.hpp"
#include "app/cli_checks.hpp"
#include "sim/error.hpp"

namespace vdwgran {

namespace {

struct AnalyzeArguments {
  analysis::AnalyzeRequest request;
  std::string rdf_norm = "slab";
  double diameter = 0.0;
  bool quiet = false;
};

void run(AnalyzeArguments& a, const CLI::App& sub) {
  analysis::AnalyzeRequest& q = a.request;
  if (sub.count("--diameter") > 0) q.diameter = a.diameter;
  try {
    q.options.rdf_normalisation = analysis::rdf_normalisation_from_string(a.rdf_norm);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--rdf-norm: ") + e.what());
  }
  const analysis::AnalyzeResult result = analysis::run_analyze(q);
  if (!a.quiet) {
    const analysis::AnalysisReport& r = result.report;
    std::printf(
        "%s: %s, %zu frames (%zu..%zu; averages over %zu..%zu), N = %zu, dense %.3f, "
        "crystalline %.3f of the plug, FCC %.3f HCP %.3f, mean Z dense %.2f, %.3f s/frame\n",
        r.input_path.c_str(), r.phase.c_str(), r.frames.size(), r.first, r.last, r.average_first,
        r.average_last, r.n_particles, r.mean.at("dense_fraction"),
        r.mean.at("plug_crystalline_fraction"), r.mean.at("fcc_fraction"),
        r.mean.at("hcp_fraction"), r.mean.at("mean_z_dense"), r.median_frame_seconds);
    std::printf("wrote %s and %s\n", result.analysis_path.c_str(), result.summary_path.c_str());
  }
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArguments>();
  analysis::AnalyzeRequest& q = args->request;
  analysis::AnalysisOptions& o = q.options;
  analysis::PhaseThresholds& t = o.phase;
  CLI::App* sub =
      app.add_subcommand("analyze",
                         "Structure analysis of an H5MD trajectory: g(r), q6/q4, Z, solid bonds, "
                         "a-CNA structures, clusters, x profile, phase label, nucleation -> "
                         "analysis.h5 and summary.json");
  sub->add_option("input", q.input, "TRAJ.h5 or a run directory holding traj.h5")->required();
  sub->add_option("-o,--output", q.output,
                  "output directory, or FILE.h5 (default: next to the input)");
  sub->add_option("--summary", q.summary, "summary.json path (default: beside analysis.h5)");
  sub->add_option("--frames", q.frames,
                  "FIRST:LAST inclusive frame indices, negative from the end "
                  "(default: the second half of the frames)");
  sub->add_option("--average", q.average,
                  "FIRST:LAST, a window of --frames whose averages make the result (phase, "
                  "fractions, histograms, g(r)); the time series cover all of --frames "
                  "(default: all of --frames)");
  sub->add_option("--stride", q.stride, "analyse every n-th frame of the range")
      ->default_val(1)
      ->check(at_least_one());
  sub->add_option("--diameter", args->diameter,
                  "particle diameter in the units of the stored positions (m for vdwgran); "
                  "required when the file has no /parameters/derived/diameter");
  sub->add_option("--group", q.group, "particle group under /particles")->default_val("all");
  sub->add_option("--rc", o.rc_d, "neighbour radius for Z, q_l and contacts, in d")
      ->default_val(o.rc_d);
  sub->add_option("--solid-rc", o.solid_rc_d,
                  "neighbour shell of the solid-bond test (q6m vectors, d6, crystalline, "
                  "solid and dense clusters) and of the a-CNA neighbour search, in d")
      ->default_val(o.solid_rc_d);
  sub->add_option("--nucleus-size", o.nucleus_size,
                  "nucleation: the first frame whose largest solid cluster holds this many")
      ->default_val(o.nucleus_size);
  sub->add_option("--rdf-rmax", o.rdf_r_max_d, "g(r) range in d (0: skip g(r))")
      ->default_val(o.rdf_r_max_d);
  sub->add_option("--rdf-dr", o.rdf_dr_d, "g(r) bin width in d")->default_val(o.rdf_dr_d);
  sub->add_option("--rdf-norm", args->rdf_norm,
                  "g(r) edge correction: slab (walls at 0 and Lz), slab-accessible "
                  "(centres in [d/2, Lz-d/2]) or none (Eq. 6 as printed)")
      ->default_val("slab");
  sub->add_option("--q-bins", o.q_bins, "bins of the q6/q4 histograms on [0,1]")
      ->default_val(o.q_bins);
  sub->add_option("--local-radius", t.local_radius_d, "probe radius of the local phi, in d")
      ->default_val(t.local_radius_d);
  sub->add_option("--dense-phi", t.dense_local_phi, "dense particle: local phi >= this")
      ->default_val(t.dense_local_phi);
  sub->add_option("--profile-bin", t.profile_bin_d, "x-profile bin width in d")
      ->default_val(t.profile_bin_d);
  sub->add_option("--plug-fraction", t.plug_fraction,
                  "coexistence: the plug (largest dense cluster) holds >= this of N")
      ->default_val(t.plug_fraction);
  sub->add_option("--density-contrast", t.density_contrast,
                  "coexistence: the plug's mean local phi >= this times that of the rest")
      ->default_val(t.density_contrast);
  sub->add_option("--cluster-fraction", t.cluster_fraction,
                  "cluster state: largest spanning contact cluster holds >= this of N")
      ->default_val(t.cluster_fraction);
  sub->add_option("--pc-fraction", t.pc_crystalline_fraction,
                  "PC-gas (else RCP-gas): crystalline fraction of the plug >= this")
      ->default_val(t.pc_crystalline_fraction);
  sub->add_option("--liquid-phi", t.liquid_local_phi,
                  "liquid (else homogeneous gas): mean local phi >= this")
      ->default_val(t.liquid_local_phi);
  sub->add_option("--solid-bond", t.solid_bond_threshold,
                  "ten Wolde-Frenkel: solid bond when normalised q6.q6* > this")
      ->default_val(t.solid_bond_threshold);
  sub->add_option("--min-solid-bonds", t.min_solid_bonds,
                  "crystalline particle: at least this many solid bonds")
      ->default_val(t.min_solid_bonds);
  sub->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  sub->callback([args, sub]() { run(*args, *sub); });
}

}  // namespace vdwgran
