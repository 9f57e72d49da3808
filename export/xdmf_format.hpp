// The XDMF sidecar of `vdwgran export --format xdmf` (issue 17): an XDMF 3 file that ParaView
// opens as a time series of points. It copies no data: every array is a reference
// "FILE.h5:/path" into traj.h5 (and analysis.h5), FILE relative to the .xdmf file. One Grid
// per frame in a Temporal collection: Topology Polyvertex, Geometry XYZ as a HyperSlab of
// frame i of /particles/all/position/value, Attributes velocity (the same slab of the
// velocities), radius (/particles/all/diameter / 2, a Function), and on the analysed frame
// q6, coordination, crystalline and cluster from analysis.h5's /last_frame; Time from
// /particles/all/position/time. Lengths in m, velocities in m/s, as in traj.h5.
#pragma once
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "export/trajectory_input.hpp"

namespace vdwgran::exporting {

struct XdmfSources {
  std::string traj_file, traj_ref;          // the file read, and its name as the XML gives it
  std::string analysis_file, analysis_ref;  // "" when no analysis columns are written
  std::size_t analysed_frame = 0;
};

// InputError when a dataset the sidecar names is missing or has another shape.
void write_xdmf(std::ostream& out, const TrajectoryInfo& t, const std::vector<std::size_t>& frames,
                const XdmfSources& sources);

}  // namespace vdwgran::exporting
