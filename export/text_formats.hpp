// The two text formats of `vdwgran export`, one frame at a time:
// - extended XYZ (ASE, OVITO): the cell, pbc, the walls and the time in the comment line;
// - LAMMPS dump (OVITO, VMD, MDAnalysis): the walls are the z bounds of the box ("ff").
// Lengths in the chosen unit (the particle diameter by default), velocities in that unit per
// second, time in seconds.
#pragma once
#include <ostream>
#include <string>

#include "export/trajectory_input.hpp"

namespace vdwgran::exporting {

struct LengthUnit {
  std::string name;  // "d", "m" or "um"
  double metres;     // the size of one unit
};

// `columns` (may be null): q6, coordination, crystalline and cluster label, written only
// when they belong to this frame.
void write_extxyz_frame(std::ostream& out, const TrajectoryInfo& t, const Frame& f,
                        const ParticleColumns* columns, const LengthUnit& unit);
// `time_item`: an ITEM: TIME before ITEM: TIMESTEP, as LAMMPS writes with dump_modify time yes
// (OVITO reads it; MDAnalysis 2.4 cannot).
void write_lammps_frame(std::ostream& out, const TrajectoryInfo& t, const Frame& f,
                        const ParticleColumns* columns, const LengthUnit& unit, bool time_item);

}  // namespace vdwgran::exporting
