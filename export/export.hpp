// The `vdwgran export` use case: frames of a vdwgran trajectory as extended XYZ or LAMMPS dump,
// or an XDMF sidecar pointing into traj.h5 (ParaView), with the per-particle results of an
// analysis.h5 beside it. The command-line layer (app/export_command.cpp) only fills an
// ExportRequest.
#pragma once
#include <cstddef>
#include <string>

namespace vdwgran::exporting {

struct ExportRequest {
  std::string input;   // TRAJ.h5 or a run directory holding traj.h5
  std::string output;  // "" (traj.xyz / traj.lammpstrj / traj.xdmf beside the input) or a file
  std::string format;  // "xyz" | "lammps" | "xdmf"; "" from the output's extension, else xyz
  std::string frames;  // FIRST:LAST as in `analyze`; "" means every frame
  std::size_t stride = 1;
  std::string length_unit;  // "d" | "m" | "um"; "" is d (xdmf: only m, the file's own)
  std::string analysis;     // "" (analysis.h5 beside the input, when there) or a file
  bool no_analysis = false;
  bool force = false;      // overwrite an existing output
  bool time_item = false;  // LAMMPS: ITEM: TIME in every frame
};

struct ExportResult {
  std::string output, format;
  std::size_t frames = 0, first = 0, last = 0;
  std::string analysis;  // the analysis.h5 whose columns were written ("" if none)
  std::size_t analysed_frame = 0;
  std::string note;  // why an analysis.h5 beside the input was not used, or ""
};

// Validates the request (InputError naming the option, the value and what is allowed), then
// writes OUTPUT.tmp and renames it to OUTPUT.
ExportResult run_export(const ExportRequest& request);

}  // namespace vdwgran::exporting
