#include "app/export_command.hpp"

#include <cstdio>
#include <memory>

#include "app/cli_checks.hpp"
#include "export/export.hpp"

namespace vdwgran {

void add_export_command(CLI::App& app) {
  auto q = std::make_shared<exporting::ExportRequest>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("export",
                                     "Frames of a trajectory as extended XYZ (ASE, OVITO), "
                                     "LAMMPS dump (OVITO, VMD, MDAnalysis) or an XDMF sidecar "
                                     "pointing into traj.h5 (ParaView), with radius, "
                                     "velocities, time, step, the walls, and q6 / coordination / "
                                     "crystalline / cluster from an analysis.h5");
  sub->add_option("input", q->input, "TRAJ.h5 or a run directory holding traj.h5")->required();
  sub->add_option("-o,--output", q->output,
                  "output file (default: traj.xyz, traj.lammpstrj or traj.xdmf beside the input)");
  sub->add_option(
      "--format", q->format,
      "xyz (extended XYZ), lammps (LAMMPS dump) or xdmf (XDMF sidecar naming the datasets of "
      "traj.h5, for ParaView); default: from the output's extension, else xyz");
  sub->add_option("--frames", q->frames,
                  "FIRST:LAST inclusive frame indices, negative from the end, as in analyze "
                  "(default: every frame)");
  sub->add_option("--stride", q->stride, "every n-th frame of the range")
      ->default_val(1)
      ->check(at_least_one());
  sub->add_option("--length-unit", q->length_unit,
                  "d (particle diameters, the default), m or um; velocities per second "
                  "(xdmf: m only, the units of traj.h5)");
  sub->add_option(
      "--analysis", q->analysis,
      "analysis.h5 whose /last_frame columns are written with the frame they belong to "
      "(default: analysis.h5 beside the input, when it is an analysis of this trajectory)");
  sub->add_flag("--no-analysis", q->no_analysis, "write no analysis columns");
  sub->add_flag("--time-item", q->time_item,
                "LAMMPS: an ITEM: TIME in every frame (OVITO reads it; MDAnalysis 2.4 cannot)");
  sub->add_flag("--force", q->force, "overwrite an existing output file");
  sub->add_flag("-q,--quiet", *quiet, "print nothing on success");
  sub->callback([q, quiet] {
    const exporting::ExportResult r = exporting::run_export(*q);
    if (!r.note.empty()) std::fprintf(stderr, "vdwgran: warning: %s\n", r.note.c_str());
    if (*quiet) return;
    std::printf("wrote %s (%s): %zu frames (%zu..%zu)", r.output.c_str(), r.format.c_str(),
                r.frames, r.first, r.last);
    if (!r.analysis.empty())
      std::printf("; q6, coordination, crystalline, cluster from %s on frame %zu",
                  r.analysis.c_str(), r.analysed_frame);
    std::printf("\n");
  });
}

}  // namespace vdwgran
