#include "export/text_formats.hpp"

#include <cstdio>

namespace vdwgran::exporting {
namespace {

// Twelve significant digits: positions in d to 1e-10 d, whatever the box.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

bool columns_here(const ParticleColumns* c, const Frame& f) {
  return c != nullptr && c->frame == f.index;
}

}  // namespace

void write_extxyz_frame(std::ostream& out, const TrajectoryInfo& t, const Frame& f,
                        const ParticleColumns* columns, const LengthUnit& unit) {
  const double s = 1.0 / unit.metres;
  const bool analysed = columns_here(columns, f);
  out << t.n_particles << "\n";
  out << "Lattice=\"" << num(t.box[0] * s) << " 0 0 0 " << num(t.box[1] * s) << " 0 0 0 "
      << num(t.box[2] * s) << "\" Origin=\"0 0 " << num(f.wall_bottom * s) << "\" pbc=\""
      << (t.periodic[0] ? "T" : "F") << " " << (t.periodic[1] ? "T" : "F") << " "
      << (t.periodic[2] ? "T" : "F") << "\"";
  out << " Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1";
  if (analysed) out << ":q6:R:1:coordination:I:1:crystalline:I:1:cluster:I:1";
  out << " Time=" << num(f.time) << " step=" << f.step << " frame=" << f.index
      << " wall_z_bottom=" << num(f.wall_bottom * s) << " wall_z_top=" << num(f.wall_top * s)
      << " length_unit=" << unit.name << " time_unit=s analysed=" << (analysed ? "T" : "F") << "\n";
  const std::string radius = num(0.5 * t.diameter * s);
  for (std::size_t i = 0; i < t.n_particles; ++i) {
    const double* p = &f.position[3 * i];
    const double* v = &f.velocity[3 * i];
    out << "X " << num(p[0] * s) << " " << num(p[1] * s) << " " << num(p[2] * s) << " "
        << num(v[0] * s) << " " << num(v[1] * s) << " " << num(v[2] * s) << " " << radius;
    if (analysed)
      out << " " << num(columns->q6[i]) << " " << columns->coordination[i] << " "
          << columns->crystalline[i] << " " << columns->cluster_label[i];
    out << "\n";
  }
}

void write_lammps_frame(std::ostream& out, const TrajectoryInfo& t, const Frame& f,
                        const ParticleColumns* columns, const LengthUnit& unit, bool time_item) {
  const double s = 1.0 / unit.metres;
  const bool analysed = columns_here(columns, f);
  if (time_item) out << "ITEM: TIME\n" << num(f.time) << "\n";
  out << "ITEM: TIMESTEP\n" << f.step << "\nITEM: NUMBER OF ATOMS\n" << t.n_particles << "\n";
  out << "ITEM: BOX BOUNDS " << (t.periodic[0] ? "pp" : "ff") << " "
      << (t.periodic[1] ? "pp" : "ff") << " " << (t.periodic[2] ? "pp" : "ff") << "\n";
  out << "0 " << num(t.box[0] * s) << "\n0 " << num(t.box[1] * s) << "\n"
      << num(f.wall_bottom * s) << " " << num(f.wall_top * s) << "\n";
  out << "ITEM: ATOMS id type x y z vx vy vz radius";
  if (analysed) out << " q6 coordination crystalline cluster";
  out << "\n";
  const std::string radius = num(0.5 * t.diameter * s);
  for (std::size_t i = 0; i < t.n_particles; ++i) {
    const double* p = &f.position[3 * i];
    const double* v = &f.velocity[3 * i];
    out << i + 1 << " 1 " << num(p[0] * s) << " " << num(p[1] * s) << " " << num(p[2] * s) << " "
        << num(v[0] * s) << " " << num(v[1] * s) << " " << num(v[2] * s) << " " << radius;
    if (analysed)
      out << " " << num(columns->q6[i]) << " " << columns->coordination[i] << " "
          << columns->crystalline[i] << " " << columns->cluster_label[i];
    out << "\n";
  }
}

}  // namespace vdwgran::exporting
