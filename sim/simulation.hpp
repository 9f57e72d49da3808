// The simulation: state + force laws + neighbour list + walls, advanced by velocity Verlet.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sim/drive.hpp"
#include "sim/neighbour.hpp"
#include "sim/observables.hpp"
#include "sim/params.hpp"
#include "sim/scene.hpp"
#include "sim/schedule.hpp"
#include "sim/state.hpp"

namespace vdwgran {

template <class Vdw>
struct ForceInputs;  // pair_kernel.hpp

// Wall seconds spent in each phase of the step since construction (for `make bench`).
struct StepTimers {
  double integration = 0;  // walls, books (and the first kick and drift when not fused)
  double neighbours = 0;   // wrap, spatial order, list rebuild
  double pairs = 0;        // the pair pass
  // The particle pass: the sums of the slots naming each particle, walls, second kick, the
  // next first kick and drift.
  double particles = 0;
  // Of the fused passes: the busiest thread's seconds and the threads' mean, summed over
  // steps (their ratio is the load balance; blocks left to wait for all pairs are not counted).
  double busiest_thread = 0, mean_thread = 0;
};

// Which form of the pair loop runs: by default the vector form with AVX-512, else AVX2, where
// the CPU has it, and on a CPU with neither the faster of scalar and vector per block, by
// trial (scalar where the branches predict: see PairForms in simulation.cpp), which
// timed_baseline forces. Every form gives the same bits (tested); forcing one only changes
// the speed.
enum class PairKernel {
  automatic,
  scalar,
  vector_baseline,
  vector_avx2,
  vector_avx512,
  timed_baseline
};
PairKernel pair_kernel();
// Throws std::invalid_argument for vector_avx2 (vector_avx512) on a CPU without AVX2 (AVX-512).
void set_pair_kernel(PairKernel kernel);

class Simulation {
 public:
  // Builds the initial state the scene asks for (seeded gas or explicit) and evaluates the
  // forces at t = 0.
  explicit Simulation(const Scene& scene);
  // Continues from a saved state (resume): forces and books come from `state`.
  Simulation(const Scene& scene, State state, const State& list_reference,
             const std::vector<std::uint8_t>& contact_states, long list_builds,
             double initial_energy);

  // Partial sums of one block of slots in one force evaluation.
  struct BlockSums {
    double pair_loss = 0, wall_loss = 0, wall_power = 0;  // W
    std::uint64_t new_contacts = 0, new_wall_contacts = 0;
    double contact_energy = 0, vdw_energy = 0, max_overlap = 0;  // with_energy only
    std::uint64_t contacts = 0;
  };

  // One velocity-Verlet step; `with_energy` also evaluates the potential energies (thermo).
  void step(bool with_energy);
  // The totals at the current step; requires the last evaluation to have had with_energy.
  Thermo thermo() const;

  // Storage order changes at neighbour rebuilds: use state().slots()[id] to find a particle.
  const State& state() const { return state_; }
  const Scene& scene() const { return scene_; }
  const Derived& derived() const { return derived_; }
  const NeighbourList& neighbours() const { return list_; }
  double time() const { return double(state_.step) * scene_.dt; }
  double initial_energy() const { return initial_energy_; }
  const StepTimers& timers() const { return timers_; }
  // FNV-1a of step, positions and velocities: the state's fingerprint in tests and logs.
  std::string state_hash() const;

 private:
  enum class Pass { initial, step };
  void kick_drift();
  void take_drift();
  double largest_move_sq() const;
  void refresh_neighbours();
  void wrap_positions();
  void evaluate(Pass pass, bool with_energy);
  template <class Vdw, bool kEnergy>
  void evaluate_with(const Vdw& vdw, Pass pass);
  void size_scratch(bool with_energy);
  template <class Vdw>
  ForceInputs<Vdw> force_inputs(const Vdw& vdw, Pass pass);
  void close_books(Pass pass);
  double mechanical_energy() const;

  Scene scene_;
  Derived derived_;
  Drive drive_;
  State state_;
  NeighbourList list_;
  WallState walls_{};
  double initial_energy_ = 0;
  bool energies_current_ = false;
  // Scratch, per slot of the transposed neighbour list (and its padding slot): the force on
  // the lower slot of the pair, and the terms of the block sums taken in entry order.
  struct SlotScratch {
    std::vector<double> fx, fy, fz, loss, contact_energy, vdw_energy;
  } slot_;
  // Per block of slots, what the force evaluation keeps: its sums, its largest squared
  // displacement, the choice of pair loop. Each record has cache lines of its own: threads
  // write neighbouring blocks every step, and a line shared by two cores moves between them
  // on every write.
  struct alignas(64) Block {
    BlockSums sums;
    double moved = 0;           // largest squared displacement since the last neighbour build
    double pair_loss = 0;       // without energies: its pair losses, from its LossChain
    double scalar_seconds = 0;  // of its scalar pair-loop trial
    std::uint8_t vector = 0;    // the vector form of the pair loop is faster
  };
  std::vector<Block> blocks_;
  BlockSchedule schedule_;               // which thread runs which blocks
  std::vector<double> pvx_, pvy_, pvz_;  // the dashpot predictor v + dt/2 f/m, per slot
  // The next step's first half kick and drift, done by the particle pass of the last force
  // evaluation while its data were in cache (see kick_drift): positions, velocities and
  // predictor, swapped in by take_drift. `ready` only after an evaluation.
  struct Drift {
    std::vector<double> x, y, z, vx, vy, vz, pvx, pvy, pvz;
    bool ready = false;
  } next_;
  long evaluations_since_build_ = 0;
  BlockSums last_{};  // the totals of the last evaluation
  StepTimers timers_{};
};

}  // namespace vdwgran
