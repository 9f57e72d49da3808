#include "sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "sim/cpu.hpp"
#include "sim/error.hpp"
#include "sim/hash.hpp"
#include "sim/init.hpp"
#include "sim/pair_kernel.hpp"

namespace vdwgran {
namespace {

// The vector form of the pair loop takes four doubles or more at a time.
bool wide_vectors() {
#if defined(__AVX2__)
  return true;
#else
  return cpu_has_avx2();
#endif
}

PairKernel& chosen_kernel() {
  static PairKernel kernel = PairKernel::automatic;
  return kernel;
}

}  // namespace

PairKernel pair_kernel() { return chosen_kernel(); }

void set_pair_kernel(PairKernel kernel) {
  if (kernel == PairKernel::vector_avx2 && !cpu_has_avx2())
    throw std::invalid_argument("set_pair_kernel: this CPU has no AVX2");
  if (kernel == PairKernel::vector_avx512 && !cpu_has_avx512())
    throw std::invalid_argument("set_pair_kernel: this CPU has no AVX-512 (F, DQ, VL, BW)");
  chosen_kernel() = kernel;
}

Simulation::Simulation(const Scene& scene)
    : scene_(scene),
      derived_(derive(scene)),
      drive_(scene),
      state_(initial_state(scene, derived_)),
      list_(PeriodicBox{derived_.box[0], derived_.box[1]}, derived_.reach,
            scene.skin_d * scene.diameter) {
  blocks_.resize((state_.size() + kSumBlock - 1) / kSumBlock);
  walls_ = drive_.at(0.0);
  wrap_positions();
  const std::vector<std::uint32_t> order = list_.spatial_order(state_);
  state_.permute(order);
  list_.build(state_, &order);
  evaluate(Pass::initial, true);
  initial_energy_ = mechanical_energy();
}

Simulation::Simulation(const Scene& scene, State state, const State& list_reference,
                       const std::vector<std::uint8_t>& contact_states, long list_builds,
                       double initial_energy)
    : scene_(scene),
      derived_(derive(scene)),
      drive_(scene),
      state_(std::move(state)),
      list_(PeriodicBox{derived_.box[0], derived_.box[1]}, derived_.reach,
            scene.skin_d * scene.diameter),
      initial_energy_(initial_energy) {
  blocks_.resize((state_.size() + kSumBlock - 1) / kSumBlock);
  walls_ = drive_.at(time());
  list_.restore(list_reference, contact_states, list_builds);
}

// One step of velocity Verlet, t -> t + dt:
//   1. first half kick and drift: v(t+dt/2) = v(t) + dt/2 f(t)/m, x(t+dt) = x(t) + dt v(t+dt/2);
//   2. walls at t + dt;
//   3. if some particle moved more than half the skin: storage re-ordered along space and the
//      neighbour list rebuilt;
//   4. forces at t + dt, then the second half kick v(t+dt) = v(t+dt/2) + dt/2 f(t+dt)/m,
//      and the energy books (trapezoid rule).
// The dashpots need v(t+dt), which the second kick only gives after the forces: they use the
// predictor v~(t+dt) = v(t+dt/2) + dt/2 f(t)/m = v(t) + dt f(t)/m (the scheme LAMMPS and most
// DEM codes use, with the half step made explicit), whose error is O(dt^2 df/dt) per step.
void Simulation::step(bool with_energy) {
  PhaseClock clock;
  next_.ready ? take_drift() : kick_drift();  // 1
  ++state_.step;
  walls_ = drive_.at(time());  // 2
  clock.lap(timers_.integration);
  const double skin = scene_.skin_d * scene_.diameter;
  if (largest_move_sq() > 0.25 * skin * skin) {  // 3
    refresh_neighbours();
    clock.lap(timers_.neighbours);
  }
  evaluate(Pass::step, with_energy);  // 4, and the books
}

// The largest squared displacement since the last neighbour build, from the blocks' (which
// step 1 leaves).
double Simulation::largest_move_sq() const {
  double moved_sq = 0;
  for (const Block& b : blocks_) moved_sq = std::max(moved_sq, b.moved);
  return moved_sq;
}

// Storage re-ordered along space (the predictor with it) and the neighbour list rebuilt.
void Simulation::refresh_neighbours() {
  wrap_positions();
  const std::vector<std::uint32_t> order = list_.spatial_order(state_);
  state_.permute(order, {&pvx_, &pvy_, &pvz_});
  list_.build(state_, &order);
  evaluations_since_build_ = 0;
}

// Positions are wrapped into the periodic box only when the neighbour list is rebuilt: in
// between, a particle strays at most half the skin outside [0, L), which the minimum-image
// differences of the pair loop absorb, and the displacement since the last build is then a
// plain difference.
void Simulation::wrap_positions() {
  const double lx = derived_.box[0], ly = derived_.box[1];
  for (std::size_t i = 0; i < state_.size(); ++i) {
    double& x = state_.x[i];
    double& y = state_.y[i];
    // x in (-ulp(L)/2, 0) rounds to exactly L when L is added: that is the box corner, 0.
    if (x < 0.0)
      x = x + lx < lx ? x + lx : 0.0;
    else if (x >= lx)
      x -= lx;
    if (y < 0.0)
      y = y + ly < ly ? y + ly : 0.0;
    else if (y >= ly)
      y -= ly;
    // The cell list needs every particle inside the box: a NaN, or a particle that moved
    // more than a box length in one step, stops the run here rather than crashing there.
    if (!(x >= 0.0 && x < lx && y >= 0.0 && y < ly) || !std::isfinite(state_.z[i])) {
      std::ostringstream os;
      os << "step " << state_.step << " (t = " << time() << " s): particle " << state_.id[i]
         << " left the periodic box: at (" << x << ", " << y << ", " << state_.z[i]
         << ") m after wrapping (not finite, or it moved more than a box length "
         << "in one step); the time step run.dt = " << scene_.dt << " s may be too large";
      throw SimulationError(os.str());
    }
  }
}

namespace {

// Step 1 of Simulation::step for slots [begin, end): the first half kick v' = v + dt/2 f/m,
// the dashpot predictor v~ = v' + dt/2 f/m and the drift x' = x + dt v' (not wrapped: see
// wrap_positions), into the *_out arrays, which may be the inputs themselves. With
// kSecondKick (the particle pass of a step, which does this for the next step) the previous
// step's second half kick v += dt/2 f/m comes first, into v_now. Returns the largest squared
// displacement from the reference positions r of the last neighbour build; the max of
// non-negative numbers is exact in any order, so vectorising it changes no bit.
struct DriftArrays {
  const double *x, *y, *z, *vx, *vy, *vz, *fx, *fy, *fz, *rx, *ry, *rz;
  double *vx_now, *vy_now, *vz_now;
  double *x_out, *y_out, *z_out, *vx_out, *vy_out, *vz_out, *pvx, *pvy, *pvz;
  double dt, half;
};

template <bool kSecondKick>
[[gnu::always_inline]] inline double kick_drift_body(const DriftArrays& in, std::size_t begin,
                                                     std::size_t end) {
  const DriftArrays a = in;  // a local copy: the loop's stores cannot alias it
  double worst = 0;
#pragma omp simd reduction(max : worst)
  for (std::size_t i = begin; i < end; ++i) {
    double vx = a.vx[i], vy = a.vy[i], vz = a.vz[i];
    if constexpr (kSecondKick) {
      vx += a.half * a.fx[i], vy += a.half * a.fy[i], vz += a.half * a.fz[i];
      a.vx_now[i] = vx, a.vy_now[i] = vy, a.vz_now[i] = vz;
    }
    vx += a.half * a.fx[i], vy += a.half * a.fy[i], vz += a.half * a.fz[i];
    a.pvx[i] = vx + a.half * a.fx[i], a.pvy[i] = vy + a.half * a.fy[i],
    a.pvz[i] = vz + a.half * a.fz[i];
    const double x = a.x[i] + a.dt * vx, y = a.y[i] + a.dt * vy, z = a.z[i] + a.dt * vz;
    a.vx_out[i] = vx, a.vy_out[i] = vy, a.vz_out[i] = vz;
    a.x_out[i] = x, a.y_out[i] = y, a.z_out[i] = z;
    const double dx = x - a.rx[i], dy = y - a.ry[i], dz = z - a.rz[i];
    const double moved = dx * dx + dy * dy + dz * dz;
    worst = moved > worst ? moved : worst;
  }
  return worst;
}

using KickDrift = double (*)(const DriftArrays&, std::size_t, std::size_t);

template <bool kSecondKick>
double kick_drift_baseline(const DriftArrays& a, std::size_t begin, std::size_t end) {
  return kick_drift_body<kSecondKick>(a, begin, end);
}

#if defined(__x86_64__) && !defined(__AVX2__)
template <bool kSecondKick>
[[gnu::target("avx2")]] double kick_drift_avx2(const DriftArrays& a, std::size_t begin,
                                               std::size_t end) {
  return kick_drift_body<kSecondKick>(a, begin, end);
}
#endif

template <bool kSecondKick>
KickDrift kick_drift_block() {
#if defined(__x86_64__) && !defined(__AVX2__)
  if (cpu_has_avx2()) return kick_drift_avx2<kSecondKick>;
#endif
  return kick_drift_baseline<kSecondKick>;
}

}  // namespace

// Step 1 in place, block by block, with each block's largest squared displacement since the
// last neighbour-list build in blocks_[b].moved. The particle pass of each force evaluation does
// the same for the step after it, into next_ (the same operations on the same numbers, so the same
// bits): this pass only runs on the first step after a resume.
void Simulation::kick_drift() {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  for (auto* v : {&pvx_, &pvy_, &pvz_}) v->resize(n);
  State& s = state_;
  // The arrays in DriftArrays' groups, a line each.
  // clang-format off
  const DriftArrays arrays{
      s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
      s.fx.data(), s.fy.data(), s.fz.data(),
      list_.reference_x().data(), list_.reference_y().data(), list_.reference_z().data(),
      nullptr, nullptr, nullptr,
      s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
      pvx_.data(), pvy_.data(), pvz_.data(),
      scene_.dt, 0.5 * scene_.dt / derived_.mass};
  // clang-format on
  const KickDrift kick_drift_of = kick_drift_block<false>();
  parallel_for(nblocks, n >= kParallelMin, [&](std::size_t b) {
    blocks_[b].moved = kick_drift_of(arrays, b * kSumBlock, std::min(n, (b + 1) * kSumBlock));
  });
}

// The first half kick and drift that the last evaluation did ahead (see kick_drift).
void Simulation::take_drift() {
  state_.x.swap(next_.x), state_.y.swap(next_.y), state_.z.swap(next_.z);
  state_.vx.swap(next_.vx), state_.vy.swap(next_.vy), state_.vz.swap(next_.vz);
  pvx_.swap(next_.pvx), pvy_.swap(next_.pvy), pvz_.swap(next_.pvz);
  next_.ready = false;
}

namespace {

// The terms of the block's pair sums over entries [e0, e1) in entry order (rows in slot order,
// each in list order), whatever order the pair loop took the slots in: each sum in the order
// of the row-wise loop. Slots beyond the range hold +0.0, which leaves these sums (of
// non-negative terms, or starting at +0.0) as they were.
template <class Vdw, bool kEnergy>
void ordered_pair_terms(const ForceInputs<Vdw>& in, std::size_t e0, std::size_t e1,
                        Simulation::BlockSums& sums) {
  const ForceInputs<Vdw> a = in;
  double loss = sums.pair_loss, contact_energy = sums.contact_energy, vdw_energy = sums.vdw_energy;
  for (std::size_t e = e0; e < e1; ++e) {
    const std::uint32_t k = a.entry_slot[e];
    loss += a.loss[k];
    if constexpr (kEnergy) contact_energy += a.contact_energy[k], vdw_energy += a.vdw_energy[k];
  }
  sums.pair_loss = loss;
  if constexpr (kEnergy) sums.contact_energy = contact_energy, sums.vdw_energy = vdw_energy;
}

template <class Vdw, bool kEnergy>
using PairLoop = void (*)(const ForceInputs<Vdw>&, std::size_t, std::size_t, Simulation::BlockSums&,
                          LossChain&);

// The vector form this CPU runs best.
template <class Vdw, bool kEnergy>
PairLoop<Vdw, kEnergy> vector_pair_loop() {
#if defined(__x86_64__)
  const PairKernel kernel = pair_kernel();
  if (kernel == PairKernel::vector_avx512 || (kernel == PairKernel::automatic && cpu_has_avx512()))
    return pair_loop_avx512<Vdw, kEnergy>;
  if (kernel != PairKernel::vector_baseline && kernel != PairKernel::timed_baseline &&
      cpu_has_avx2())
    return pair_loop_avx2<Vdw, kEnergy>;
#endif
  return pair_loop<Vdw, kEnergy, Lanes2>;
}

// The forms of the pair loop an evaluation may run, and how each block picks one: the faster.
// With AVX2 or AVX-512 that is the vector form on every bench scene. With SSE2 only, the
// scalar form wins where the branches predict (a dilute gas), so each form is timed on one
// evaluation soon after a neighbour rebuild (the second and third: `trial` 1 and 2), and the
// faster runs until the next rebuild; with wider vectors such a trial would only add the risk
// that a timing disturbed by the machine (an interrupt) picks the slower scalar form for a
// plug until the next rebuild. The forms give the same bits, so the choice, timing noise and
// all, changes only the speed.
template <class Vdw, bool kEnergy>
struct PairForms {
  PairLoop<Vdw, kEnergy> scalar = pair_loop<Vdw, kEnergy, double>;
  PairLoop<Vdw, kEnergy> vector = vector_pair_loop<Vdw, kEnergy>();
  PairKernel forced = pair_kernel();
  bool timed =
      forced == PairKernel::timed_baseline || (forced == PairKernel::automatic && !wide_vectors());
  long trial;  // the evaluations since the last neighbour build, when timed; else 0
};

// The terms of block b's pair losses in entry order, for a LossChain (none with energies:
// ordered_pair_terms adds them).
template <bool kEnergy, class Vdw>
LossChain pair_losses(const ForceInputs<Vdw>& in, std::size_t b) {
  LossChain chain;
  const std::size_t e0 = in.first[b * kSumBlock],
                    e1 = in.first[std::min(in.n, (b + 1) * kSumBlock)];
  if (!kEnergy) chain.slot = in.entry_slot + e0, chain.left = e1 - e0;
  return chain;
}

// The pair pass of block b: the pair loop over the block's groups of the transposed list, in
// the form the block picks (its trial record in scalar_seconds and vector), adding up `chain`
// (an earlier block's pair losses) along the way; with energies, then all the block's pair
// terms in entry order (they come before the walls' in its sums).
template <class Vdw, bool kEnergy>
Simulation::BlockSums pair_pass(const ForceInputs<Vdw>& in, std::size_t b, std::size_t groups,
                                const PairForms<Vdw, kEnergy>& forms, double& scalar_seconds,
                                std::uint8_t& vector, LossChain& chain) {
  Simulation::BlockSums sums;
  const std::size_t g0 = b * NeighbourList::kGroupsPerBlock,
                    g1 = std::min(groups, g0 + NeighbourList::kGroupsPerBlock);
  const long trial = forms.trial;
  const bool use_vector = forms.timed ? (trial == 1   ? false
                                         : trial == 2 ? true
                                                      : vector != 0)
                                      : forms.forced != PairKernel::scalar;
  const bool timing = trial == 1 || trial == 2;
  const auto started =
      timing ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  (use_vector ? forms.vector : forms.scalar)(in, g0, g1, sums, chain);
  if (timing) {
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (trial == 1)
      scalar_seconds = took;
    else
      vector = took < scalar_seconds;
  }
  if constexpr (kEnergy)
    ordered_pair_terms<Vdw, kEnergy>(in, in.first[b * kSumBlock],
                                     in.first[std::min(in.n, (b + 1) * kSumBlock)], sums);
  return sums;
}

// The particle pass over slots [begin, end) of one block, into its `sums`: each particle's
// force is its own entries' (summed by the pair loop) minus the slots naming it, plus its walls
// and its weight. kGroup: the list's grouping of the slots naming a particle (1, 2 or 4).
template <class Vdw, bool kEnergy, std::size_t kGroup>
void particle_pass(const ForceInputs<Vdw>& in, std::size_t begin, std::size_t end,
                   Simulation::BlockSums& block_sums) {
  const ForceInputs<Vdw> a = in;  // local copies: the byte stores below cannot alias them
  Simulation::BlockSums sums = block_sums;
  for (std::size_t i = begin; i < end; ++i) {
    // i's own entries, summed by the pair loop, then minus the slots naming i, in entry
    // order, in groups of kGroup; the padding names the padding slot, whose force is +0.0,
    // and x - (+0.0) is x for every x: the bits of the plain sum, no branch.
    double fx = a.fx[i], fy = a.fy[i], fz = a.fz[i];
    for (std::size_t r0 = a.named_first[i]; r0 < a.named_first[i + 1]; r0 += kGroup)
      for (std::size_t r = r0; r < r0 + kGroup; ++r) {
        const std::uint32_t k = a.named[r];
        fx -= a.px[k], fy -= a.py[k], fz -= a.pz[k];
      }
    std::uint8_t touching = 0;
    const double f_wall = wall_force<kEnergy>(a.wall, a.w, a.z[i], a.pvz[i], sums, touching);
    const std::uint8_t was = a.wall_touching[i];
    if ((touching | was) != 0)
      a.wall_touching[i] = next_wall_states(was, touching, a.z[i], a.w, a.wall.radius, a.gap,
                                            sums.new_wall_contacts);
    fz += f_wall - a.weight;
    a.fx[i] = fx, a.fy[i] = fy, a.fz[i] = fz;
  }
  block_sums = sums;
}

template <class Vdw, bool kEnergy>
using ParticlePass = void (*)(const ForceInputs<Vdw>&, std::size_t, std::size_t,
                              Simulation::BlockSums&);

template <class Vdw, bool kEnergy>
ParticlePass<Vdw, kEnergy> particle_pass_for(std::size_t group) {
  return group == 1   ? particle_pass<Vdw, kEnergy, 1>
         : group == 2 ? particle_pass<Vdw, kEnergy, 2>
                      : particle_pass<Vdw, kEnergy, 4>;
}

}  // namespace

void Simulation::evaluate(Pass pass, bool with_energy) {
  std::visit(
      [&](const auto& vdw) {
        using Vdw = std::decay_t<decltype(vdw)>;
        with_energy ? evaluate_with<Vdw, true>(vdw, pass) : evaluate_with<Vdw, false>(vdw, pass);
      },
      derived_.vdw);
  close_books(pass);
  energies_current_ = with_energy;
  next_.ready = true;
}

// The scratch of an evaluation, per slot of the transposed list, with one slot more: the
// padding of the named slots, whose force of +0.0 subtracts nothing.
void Simulation::size_scratch(bool with_energy) {
  const std::size_t slots = list_.slots() + 1;
  for (auto* v : {&slot_.fx, &slot_.fy, &slot_.fz, &slot_.loss})
    if (v->size() < slots) v->resize(slots);
  if (with_energy)
    for (auto* v : {&slot_.contact_energy, &slot_.vdw_energy})
      if (v->size() < slots) v->resize(slots);
  for (auto* v : {&slot_.fx, &slot_.fy, &slot_.fz}) (*v)[list_.padding_slot()] = 0.0;
  for (auto* v : {&next_.x, &next_.y, &next_.z, &next_.vx, &next_.vy, &next_.vz, &next_.pvx,
                  &next_.pvy, &next_.pvz})
    v->resize(state_.size());
}

// What the force loops read. The dashpots see the predicted velocities v~ (see `step`), which
// step 1 stores (once per particle: a dense plug lists five or more pairs per particle); the
// initial evaluation uses v(0).
template <class Vdw>
ForceInputs<Vdw> Simulation::force_inputs(const Vdw& vdw, Pass pass) {
  State& s = state_;
  const bool step = pass == Pass::step;
  // The fields in ForceInputs' groups, a line each.
  // clang-format off
  return {list_.slot_states(), slot_.fx.data(), slot_.fy.data(), slot_.fz.data(),
          slot_.loss.data(), slot_.contact_energy.data(), slot_.vdw_energy.data(),
          list_.offsets(), list_.column_firsts(), list_.entry_slots(), list_.named_offsets(),
          list_.named_slots(), list_.members(), list_.slot_partners(),
          s.x.data(), s.y.data(), s.z.data(),
          step ? pvx_.data() : s.vx.data(), step ? pvy_.data() : s.vy.data(),
          step ? pvz_.data() : s.vz.data(),
          s.fx.data(), s.fy.data(), s.fz.data(), s.wall_touching.data(),
          vdw, derived_.contact, derived_.wall, walls_,
          derived_.diameter, derived_.reach * derived_.reach, derived_.box[0], derived_.box[1],
          kSeparationGap_d * derived_.diameter, derived_.mass * scene_.gravity, s.size()};
  // clang-format on
}

// The force evaluation, in two passes over fixed blocks of slots, fused block by block
// (BlockSchedule::run):
//   pairs:     per pair i < j the contact law (h < 0) or the van der Waals law (h >= 0)
//              (pair_pass; the one pair loop of pair_kernel.hpp); without energies, the
//              block's pair losses in entry order along the pair loop of the next block on the
//              thread (LossChain), after its own for a thread's last;
//   particles: each particle's force, walls and gravity (particle_pass), its second half
//              kick, and the next step's first half kick and drift (into next_: the pair loop
//              of other blocks still reads x and v~).
// Each block writes only its own particles and slots, and the losses, powers and counts are
// summed per block in slot and entry order: the bits do not depend on the thread count.
template <class Vdw, bool kEnergy>
void Simulation::evaluate_with(const Vdw& vdw, Pass pass) {
  const std::size_t n = state_.size();
  size_scratch(kEnergy);
  const ForceInputs<Vdw> inputs = force_inputs(vdw, pass);
  PairForms<Vdw, kEnergy> forms;
  forms.trial = forms.timed ? evaluations_since_build_ : 0;
  const bool new_list = evaluations_since_build_++ == 0;
  const std::size_t groups = list_.groups();
  // The pair losses of the block before on the thread along its pair loop (LossChain).
  auto pairs = [&](std::size_t b, RunPlace place) {
    Block& block = blocks_[b];
    LossChain before = place.first ? LossChain{} : pair_losses<kEnergy>(inputs, b - 1);
    block.sums = pair_pass(inputs, b, groups, forms, block.scalar_seconds, block.vector, before);
    if (!place.first) blocks_[b - 1].pair_loss = before.sum;
    if (place.last) block.pair_loss = pair_losses<kEnergy>(inputs, b).finish(inputs.loss);
  };

  State& s = state_;
  // The arrays in DriftArrays' groups, a line each.
  // clang-format off
  const DriftArrays drift{
      s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
      s.fx.data(), s.fy.data(), s.fz.data(),
      list_.reference_x().data(), list_.reference_y().data(), list_.reference_z().data(),
      s.vx.data(), s.vy.data(), s.vz.data(),
      next_.x.data(), next_.y.data(), next_.z.data(), next_.vx.data(), next_.vy.data(),
      next_.vz.data(), next_.pvx.data(), next_.pvy.data(), next_.pvz.data(),
      scene_.dt, 0.5 * scene_.dt / derived_.mass};
  // clang-format on
  // A step's second half kick (not at the initial evaluation), then the next step's first.
  const KickDrift kick_drift_of =
      pass == Pass::step ? kick_drift_block<true>() : kick_drift_block<false>();
  const ParticlePass<Vdw, kEnergy> particles_of =
      particle_pass_for<Vdw, kEnergy>(list_.named_group());
  auto particles = [&](std::size_t b) {
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    particles_of(inputs, begin, end, blocks_[b].sums);
    // The kicks and drift while the block is in cache (a loop of its own: it vectorises).
    blocks_[b].moved = kick_drift_of(drift, begin, end);
  };

  const PassTimes t = schedule_.run(list_, n, n >= kParallelMin, new_list, pairs, particles);
  // The pair losses, kept aside (a waiting block's particle pass, on another thread, may have
  // been writing its sums when they were done).
  if (!kEnergy)
    for (Block& block : blocks_) block.sums.pair_loss = block.pair_loss;
  // The wall time, shared out in proportion to the threads' time in each pass.
  const double pair_share = t.pairs + t.particles > 0 ? t.pairs / (t.pairs + t.particles) : 0.5;
  timers_.pairs += pair_share * t.wall, timers_.particles += (1.0 - pair_share) * t.wall;
  timers_.busiest_thread += t.busiest, timers_.mean_thread += t.mean;
}

// Totals of the blocks in block order, then the books: W += dt/2 (P(t) + P(t+dt)), the same
// for the dashpot losses; new contacts are counted only when stepping.
void Simulation::close_books(Pass pass) {
  BlockSums total;
  for (const Block& block : blocks_) {
    const BlockSums& b = block.sums;
    total.pair_loss += b.pair_loss;
    total.wall_loss += b.wall_loss;
    total.wall_power += b.wall_power;
    total.new_contacts += b.new_contacts;
    total.new_wall_contacts += b.new_wall_contacts;
    total.contact_energy += b.contact_energy;
    total.vdw_energy += b.vdw_energy;
    total.contacts += b.contacts;
    total.max_overlap = std::max(total.max_overlap, b.max_overlap);
  }
  Books& books = state_.books;
  const double loss = total.pair_loss + total.wall_loss;
  if (pass == Pass::step) {
    books.wall_work += 0.5 * scene_.dt * (books.wall_power_prev + total.wall_power);
    books.dissipated += 0.5 * scene_.dt * (books.dissipation_prev + loss);
    books.collisions += total.new_contacts;
    books.wall_collisions += total.new_wall_contacts;
  }
  books.wall_power_prev = total.wall_power;
  books.dissipation_prev = loss;
  last_ = total;
}

double Simulation::mechanical_energy() const {
  Thermo t = thermo();
  return t.kinetic_energy + t.contact_energy + t.vdw_energy + t.gravity_energy;
}

Thermo Simulation::thermo() const {
  if (!energies_current_)
    throw std::logic_error("Simulation::thermo: energies not evaluated at this step");
  const State& s = state_;
  Thermo t{};
  t.step = s.step;
  t.time = time();
  double v2 = 0, zsum = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {  // in slot order, on one thread
    v2 += s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
    zsum += s.z[i];
  }
  t.contact_energy = last_.contact_energy;
  t.vdw_energy = last_.vdw_energy;
  t.contacts = last_.contacts;
  t.wall_work = s.books.wall_work;
  t.dissipated_energy = s.books.dissipated;
  t.collisions = s.books.collisions;
  t.wall_collisions = s.books.wall_collisions;
  t.kinetic_energy = 0.5 * derived_.mass * v2;
  t.gravity_energy = derived_.mass * scene_.gravity * zsum;
  double e = t.kinetic_energy + t.contact_energy + t.vdw_energy + t.gravity_energy;
  t.balance_residual = (e - initial_energy_) - (t.wall_work - t.dissipated_energy);
  t.wall_z = walls_.z_bottom;
  t.amplitude_d = walls_.amplitude_d;
  t.max_overlap_d = last_.max_overlap / derived_.diameter;
  return t;
}

std::string Simulation::state_hash() const {
  Fnv1a h;
  h.add_value(state_.step);
  const std::vector<std::uint32_t> slot = state_.slots();
  for (const ParticleField& p : kParticleFields)
    if (p.in_state_hash)
      for (std::uint32_t k : slot) h.add_value((state_.*p.array)[k]);  // in particle-id order
  return h.hex();
}

}  // namespace vdwgran
