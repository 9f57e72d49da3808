// The state of the system: structure-of-arrays, SI units (m, m/s, N, J).
// x and y are wrapped into [0, Lx) and [0, Ly) at each neighbour-list rebuild (in between they
// may stray by half the skin); z lies between the walls.
// Storage is re-ordered along space at neighbour-list rebuilds (for memory locality); `id`
// is each particle's permanent number, the order of the initial state and of every output.
#pragma once
#include <cstdint>
#include <vector>

#include "sim/parallel.hpp"

namespace vdwgran {

// Sums over particles are taken block by block (blocks of this many storage slots, each
// summed in slot order) and then over blocks in order: the same bits for any thread count.
inline constexpr std::size_t kSumBlock = 256;

// Contact states, for counting collisions (Books::collisions and wall_collisions: the collision
// frequency f_coll of Eqs. 8-9). The vdW force is zero for h <= 0 and finite for h > 0 (Eq. 4),
// so a resting bound pair sits at the kink h = 0 and chatters in and out of contact by ~1e-6 d,
// about once per contact time: the plain rule "touching now, not at the last evaluation"
// counted 7,644 contacts in 1 s of one bound pair at rest. So a contact is new only when the
// pair touches from kSeparated; after a contact it stays kNear until its gap h exceeds
// kSeparationGap_d * d (or the pair leaves the range of the forces, reach = d + h_c).
// Particle and wall alike (the wall has no vdW, but a particle on it under gravity is held
// by m g only, 1.7e-4 of the pair's pull at contact at the paper's check value g = 1e-4 m/s^2,
// and a bound partner's chatter kicks it off the wall and back: 75 wall contacts in 1 s for a
// column of three bound particles resting on the bottom wall with the plain rule, 1 with the
// gap; at g = 0, a shaken gas with clusters at phi = 0.33 made 18% fewer wall contacts and
// 21% fewer pair contacts with the gap).
enum ContactState : std::uint8_t { kSeparated = 0, kTouching = 1, kNear = 2 };

// The gap past which a pair (or a particle and a wall) counts as separated, in diameters:
// 0.05 d, a fifth of the vdW range (vdw.cutoff_d = 0.25 d) and
//   - 5e4 times the chatter (1e-6 d);
//   - 5 times the rattle of a bound pair at 1.3 mm/s relative (0.011 d, 12% of the well
//     depth 5.6e-15 J at the default shift): to reach 0.05 d from contact a bound pair needs
//     43% of the well, a relative speed of 2.4 mm/s (3.7 mm/s escapes);
//   - 1/18 of the Enskog free path d / (6 sqrt(2) phi chi(phi)) at phi = 0.1 (0.90 d) and 1/7
//     at phi = 0.2 (0.34 d), so that a gas collision is seldom missed: missing one takes
//     a third particle turning the pair back within 0.05 d of separation.
// Fixed here, not a scene key: it changes only the counts, never the trajectory.
inline constexpr double kSeparationGap_d = 0.05;

// What one evaluation finds: touching (h < 0), within the gap (0 <= h <= gap: kNear), or
// beyond it (kSeparated). T: an unsigned type; M: bool, or the masks of the vectorised pair
// loop (lanes.hpp: -1 for true), whose lanes these work on one by one.
template <class T = unsigned, class M = bool>
inline T contact_now(M touch, M separated) {
  return T(touch & 1) | T((!touch) & (!separated) & 1) << 1;
}
// The state after an evaluation that finds `now`: a pair within the gap stays near only if it
// was touching or near. A contact counts when now == kTouching and was == kSeparated. Without
// branches: it runs for every listed pair at every step, touching or not at random.
template <class T>
inline T next_contact_state(T was, T now) {
  return now & (1 | T((was != std::uint64_t(kSeparated)) & 1) << 1);
}

// The energy books (PHYSICS.md "Energy bookkeeping"), accumulated every step by the
// trapezoid rule from the total powers of consecutive force evaluations.
struct Books {
  double wall_work = 0;               // J, work of the wall forces on the particles
  double dissipated = 0;              // J, taken by the pair and wall dashpots
  double wall_power_prev = 0;         // W, at the previous force evaluation
  double dissipation_prev = 0;        // W, at the previous force evaluation
  std::uint64_t collisions = 0;       // new pair contacts (from kSeparated)
  std::uint64_t wall_collisions = 0;  // new wall contacts (from kSeparated)
};

struct State {
  long step = 0;
  std::vector<std::uint32_t> id;   // permanent particle number of each storage slot
  std::vector<double> x, y, z;     // positions, m
  std::vector<double> vx, vy, vz;  // velocities at the full step, m/s
  std::vector<double> fx, fy, fz;  // forces of the last evaluation, N
  // Per particle, its ContactState with the bottom wall (bits 0-1) and the top wall (bits 2-3)
  // after the last evaluation.
  std::vector<std::uint8_t> wall_touching;
  Books books;

  std::size_t size() const { return x.size(); }
  // Storage slot of each particle id (the inverse of `id`).
  std::vector<std::uint32_t> slots() const {
    std::vector<std::uint32_t> slot(id.size());
    for (std::size_t i = 0; i < id.size(); ++i) slot[id[i]] = std::uint32_t(i);
    return slot;
  }
  // Re-orders every per-particle array: new slot i takes old slot order[i].
  // `also`: more per-slot arrays to re-order with them. One array per task on the threads.
  void permute(const std::vector<std::uint32_t>& order,
               std::vector<std::vector<double>*> also = {});
  template <class T>
  static void permute_array(std::vector<T>& v, const std::vector<std::uint32_t>& order) {
    std::vector<T> out(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[order[i]];
    v.swap(out);
  }
  void resize(std::size_t n);
};

// The per-particle arrays of doubles of State, each listed once. The list drives what is done
// to every one of them: re-ordering and sizing (State), the checkpoint's state/NAME datasets,
// its content hash and its length checks (hdf5_io.cpp, checkpoint.cpp), the guards' check for
// non-finite values (guards.cpp) and, for those marked, the state hash. One entry per stored
// component, as the checkpoint names them. (id and wall_touching, of other types, are
// handled by name.)
struct ParticleField {
  const char* name;  // state/NAME in checkpoint.h5, and in the guards' messages
  std::vector<double> State::*array;
  const char* unit;    // as the guards' messages write it
  bool in_state_hash;  // part of Simulation::state_hash: the positions and velocities
};
inline const ParticleField kParticleFields[] = {
    {"x", &State::x, "m", true},     {"y", &State::y, "m", true},
    {"z", &State::z, "m", true},     {"vx", &State::vx, "m/s", true},
    {"vy", &State::vy, "m/s", true}, {"vz", &State::vz, "m/s", true},
    {"fx", &State::fx, "N", false},  {"fy", &State::fy, "N", false},
    {"fz", &State::fz, "N", false},
};

inline void State::permute(const std::vector<std::uint32_t>& order,
                           std::vector<std::vector<double>*> also) {
  for (const ParticleField& f : kParticleFields) also.push_back(&(this->*f.array));
  parallel_for(also.size() + 2, order.size() >= kParallelMin, [&](std::size_t k) {
    if (k < also.size())
      permute_array(*also[k], order);
    else if (k == also.size())
      permute_array(id, order);
    else
      permute_array(wall_touching, order);
  });
}

inline void State::resize(std::size_t n) {
  for (const ParticleField& f : kParticleFields) (this->*f.array).assign(n, 0.0);
  id.resize(n);
  for (std::size_t i = 0; i < n; ++i) id[i] = std::uint32_t(i);
  wall_touching.assign(n, 0);
}

}  // namespace vdwgran
