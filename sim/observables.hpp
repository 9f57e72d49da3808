// The observables: the totals of one step (Thermo, filled by Simulation::thermo) and the table
// that names them. The table drives every output of an observable: its series
// /observables/NAME in traj.h5 (docs/INTERFACE.md), and whether it is in the "final" totals
// of the end event in events.jsonl. A new observable is a field of Thermo, a row of the table
// and the line of Simulation::thermo that computes it.
#pragma once
#include <cstdint>
#include <variant>

namespace vdwgran {

// Totals at one step, SI units: each field after `time` is described by its row of
// kObservables.
struct Thermo {
  long step;
  double time;  // s
  double kinetic_energy, contact_energy, vdw_energy, gravity_energy;
  double wall_work, dissipated_energy;
  double balance_residual;
  std::uint64_t contacts, collisions, wall_collisions;
  double wall_z, amplitude_d;
  double max_overlap_d;
};

struct Observable {
  const char* name;  // the series /observables/NAME, and its key in "final"
  const char* unit;  // the value's unit attribute; nullptr: a count or a ratio, no attribute
  const char* description;
  // Its field of Thermo; the field's type is the series' value type (double or uint64).
  std::variant<double Thermo::*, std::uint64_t Thermo::*> field;
  bool in_final;  // also in the "final" totals of the end event (events.jsonl)
};

// Readers find a series by its name; the order is only that of creation and of the appends.
inline const Observable kObservables[] = {
    {"kinetic_energy", "J", "sum of m v^2 / 2", &Thermo::kinetic_energy, true},
    {"contact_energy", "J", "elastic energy of the overlapping pairs", &Thermo::contact_energy,
     true},
    {"vdw_energy", "J", "van der Waals energy of the pairs within the cutoff", &Thermo::vdw_energy,
     true},
    {"gravity_energy", "J", "sum of m g z", &Thermo::gravity_energy, false},
    {"wall_work", "J", "work of the wall forces on the particles since step 0", &Thermo::wall_work,
     true},
    {"dissipated_energy", "J", "taken by the pair and wall dashpots since step 0",
     &Thermo::dissipated_energy, true},
    {"energy_balance_residual", "J",
     "E(t) - E(0) - (W - D): zero up to integration error (PHYSICS.md \"Energy bookkeeping\")",
     &Thermo::balance_residual, true},
    {"contacts", nullptr, "pairs touching (h < 0) now", &Thermo::contacts, false},
    // Each counted when it begins from separated, past a gap of kSeparationGap_d since the
    // last contact (state.hpp ContactState: a resting bound pair chatters in and out of
    // contact, and counts once).
    {"collisions", nullptr, "new pair contacts since step 0", &Thermo::collisions, true},
    {"wall_collisions", nullptr, "new wall contacts since step 0", &Thermo::wall_collisions, false},
    {"wall_z", "m", "height of the bottom wall", &Thermo::wall_z, false},
    {"amplitude_d", nullptr, "amplitude A(t) / d of the walls' oscillation (sim/drive.hpp)",
     &Thermo::amplitude_d, false},
    {"max_overlap_d", nullptr, "largest pair overlap / d", &Thermo::max_overlap_d, false},
};

// Calls f(value) with the observable's value in `t`, as its own type.
template <class F>
void visit_value(const Observable& o, const Thermo& t, F&& f) {
  std::visit([&](auto member) { f(t.*member); }, o.field);
}

}  // namespace vdwgran
