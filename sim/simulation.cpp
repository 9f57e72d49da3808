#include "sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <type_traits>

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

namespace {

// Adds the seconds since the last call to one of the step's timers.
class PhaseClock {
 public:
  void lap(double& into) {
    auto now = std::chrono::steady_clock::now();
    into += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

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
  next_.ready ? take_drift() : kick_drift();  // either leaves each block's largest move
  double moved_sq = 0;
  for (const Block& b : blocks_) moved_sq = std::max(moved_sq, b.moved);
  ++state_.step;
  walls_ = drive_.at(time());
  clock.lap(timers_.integration);
  const double skin = scene_.skin_d * scene_.diameter;
  if (moved_sq > 0.25 * skin * skin) {
    wrap_positions();
    const std::vector<std::uint32_t> order = list_.spatial_order(state_);
    state_.permute(order, {&pvx_, &pvy_, &pvz_});
    list_.build(state_, &order);
    evaluations_since_build_ = 0;
    clock.lap(timers_.neighbours);
  }
  evaluate(Pass::step, with_energy);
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
         << " left the periodic box: at (" << x << ", "
         << y << ", " << state_.z[i] << ") m after wrapping (not finite, or it moved more than a box length "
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
[[gnu::always_inline]] inline double kick_drift_body(const DriftArrays& in, std::size_t begin, std::size_t end) {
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
    a.pvx[i] = vx + a.half * a.fx[i], a.pvy[i] = vy + a.half * a.fy[i], a.pvz[i] = vz + a.half * a.fz[i];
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
[[gnu::target("avx2")]] double kick_drift_avx2(const DriftArrays& a, std::size_t begin, std::size_t end) {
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
// last neighbour-list build in blocks_[b].moved. The particle pass of each force evaluation does the same for the
// step after it, into next_ (the same operations on the same numbers, so the same bits):
// this pass only runs on the first step after a resume.
void Simulation::kick_drift() {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  for (auto* v : {&pvx_, &pvy_, &pvz_}) v->resize(n);
  State& s = state_;
  const DriftArrays arrays{s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
                           s.fx.data(), s.fy.data(), s.fz.data(),
                           list_.reference_x().data(), list_.reference_y().data(), list_.reference_z().data(),
                           nullptr, nullptr, nullptr,
                           s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
                           pvx_.data(), pvy_.data(), pvz_.data(), scene_.dt, 0.5 * scene_.dt / derived_.mass};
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
void ordered_pair_terms(const ForceInputs<Vdw>& in, std::size_t e0, std::size_t e1, Simulation::BlockSums& sums) {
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

// The particle pass adds the pair losses of this many rows at a time.
constexpr std::size_t kTermRun = 8;

template <class Vdw, bool kEnergy>
using PairLoop = void (*)(const ForceInputs<Vdw>&, std::size_t, std::size_t, Simulation::BlockSums&);

// The vector form this CPU runs best.
template <class Vdw, bool kEnergy>
PairLoop<Vdw, kEnergy> vector_pair_loop() {
#if defined(__x86_64__)
  const PairKernel kernel = pair_kernel();
  if (kernel == PairKernel::vector_avx512 || (kernel == PairKernel::automatic && cpu_has_avx512()))
    return pair_loop_avx512<Vdw, kEnergy>;
  if (kernel != PairKernel::vector_baseline && kernel != PairKernel::timed_baseline && cpu_has_avx2())
    return pair_loop_avx2<Vdw, kEnergy>;
#endif
  return pair_loop<Vdw, kEnergy, Lanes2>;
}

}  // namespace

void Simulation::evaluate(Pass pass, bool with_energy) {
  switch (scene_.vdw_model) {
    case VdwModel::shifted:
      with_energy ? evaluate_with<VdwShifted, true>(derived_.vdw_shifted, pass)
                  : evaluate_with<VdwShifted, false>(derived_.vdw_shifted, pass);
      break;
    case VdwModel::hamaker:
      with_energy ? evaluate_with<VdwHamaker, true>(derived_.vdw_hamaker, pass)
                  : evaluate_with<VdwHamaker, false>(derived_.vdw_hamaker, pass);
      break;
    case VdwModel::off:
      with_energy ? evaluate_with<VdwOff, true>(VdwOff{}, pass)
                  : evaluate_with<VdwOff, false>(VdwOff{}, pass);
      break;
  }
  close_books(pass);
  energies_current_ = with_energy;
  next_.ready = true;
}

// The runs of blocks of a force evaluation on `chunks` threads, which of their blocks wait,
// and which thread takes each waiting block (see evaluate_with). Each thread takes a run of
// blocks of about equal estimated cost (7 units per listed pair, 6 per particle: their costs
// in the two passes on the bench scenes) rather than of equal count (a plug, or the denser
// gas at the bottom wall, puts more pairs in some blocks), counting the particles of a run's
// first, waiting, blocks to the thread before. A waiting block is taken by the thread whose
// pairs it needs last. The shares follow the threads' measured pace: on a shared machine one
// core can run 1.5x slower than the other for minutes, and the boundary blocks cost more than
// the estimate (their data cross between the cores); each schedule moves half the way to the
// split that would have balanced the runs measured since the last. Which thread runs which
// blocks changes the speed only, never the bits.
void Simulation::schedule(std::size_t chunks) {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  if (paces_.size() <= chunks) paces_.resize(chunks + 1);
  std::vector<double>& pace = paces_[chunks];  // kept when the thread count changes and back
  if (pace.size() != chunks) pace.assign(chunks, 1.0);
  if (run_times_.size() != chunks) run_times_.assign(chunks, RunTimes{});
  bool measured = chunks > 1;
  for (const RunTimes& r : run_times_) measured &= r.busy > 0 && r.cost > 0;
  if (measured) {
    double mean = 0;
    for (const RunTimes& r : run_times_) mean += r.busy / r.cost / double(chunks);
    for (std::size_t c = 0; c < chunks; ++c)  // within [0.5, 2]: no run is left empty
      pace[c] = std::clamp(0.5 * pace[c] + 0.5 * run_times_[c].busy / run_times_[c].cost / mean, 0.5, 2.0);
  }
  double inverse_pace = 0;
  for (const double p : pace) inverse_pace += 1.0 / p;
  chunk_first_.resize(chunks + 1);
  const auto cost_below = [&](std::size_t b) {  // of blocks [0, b)
    const std::size_t end = std::min(n, b * kSumBlock);
    return 7.0 * double(list_.first(end)) + 6.0 * double(end);
  };
  const auto waits = [&](std::size_t b, std::size_t run_first) { return list_.first_owner_block(b) < run_first; };
  for (int round = 0; round < 2; ++round) {  // the second with the waiting blocks counted before
    std::size_t b = 0;
    double before = 0;  // the share of the runs before c
    for (std::size_t c = 0; c <= chunks; ++c) {
      double share = cost_below(nblocks) * before;
      if (c < chunks) before += 1.0 / pace[c] / inverse_pace;
      if (round == 1 && c > 0 && c < chunks)
        for (std::size_t w = chunk_first_[c]; w < chunk_first_[c + 1] && waits(w, chunk_first_[c]); ++w)
          share -= 6.0 * double(std::min(n, (w + 1) * kSumBlock) - w * kSumBlock);
      while (b < nblocks && cost_below(b) < share) ++b;
      chunk_first_[c] = c == chunks ? nblocks : std::max(b, c > 0 ? chunk_first_[c - 1] : 0);
    }
  }
  waiting_.assign(nblocks, 0);
  takes_.resize(chunks);
  for (auto& taken : takes_) taken.clear();
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t b = chunk_first_[c]; b < chunk_first_[c + 1]; ++b) {
      if (!waits(b, chunk_first_[c])) continue;
      waiting_[b] = 1;
      // The run whose needed pairs come last: the largest share of its run done by then.
      std::size_t taker = c, r = 0;
      double latest = -1;
      for (const std::uint32_t* d = list_.needed_blocks_begin(b); d != list_.needed_blocks_end(b); ++d) {
        while (*d >= chunk_first_[r + 1]) ++r;
        const double done = double(*d + 1 - chunk_first_[r]) / double(chunk_first_[r + 1] - chunk_first_[r]);
        if (done > latest) latest = done, taker = r;
      }
      takes_[taker].push_back(std::uint32_t(b));
    }
  for (std::size_t c = 0; c < chunks; ++c) {
    run_times_[c].cost = cost_below(chunk_first_[c + 1]) - cost_below(chunk_first_[c]);
    run_times_[c].busy = 0;
  }
}

// The force evaluation, in two passes over fixed blocks of slots (fused block by block below):
//   pairs:     the one pair loop (pair_kernel.hpp), over the groups of the block's particles
//              in the transposed neighbour list: per pair i < j the contact law (h < 0) or the
//              van der Waals law (h >= 0); the force on i is summed in i's lane (its own
//              entries, in row order) and stored in the pair's slot; with energies, the block's
//              pair terms (losses, energies) are then added up in entry order.
//   particles: each particle subtracts the forces of the slots that name it (in the list's
//              fixed entry order), adds its walls and gravity, takes its second half kick, and
//              the next step's first half kick and drift (into next_: the pair loop of other
//              blocks still reads x and v~); without energies, the block's pair losses are
//              added up in entry order along the way.
// The dashpots see the predicted velocities v~ = v(t+dt/2) + dt/2 f(t)/m (see `step`), which
// step 1 stores (once per particle: a dense plug lists five or more pairs per particle);
// the initial evaluation uses v(0). Each block writes only its own particles and slots, and
// the losses, powers and counts are summed per block in slot and entry order: the bits do not
// depend on the thread count.
template <class Vdw, bool kEnergy>
void Simulation::evaluate_with(const Vdw& vdw, Pass pass) {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  // One slot more, the padding of the named slots: a force of +0.0, which subtracts nothing.
  const std::size_t slots = list_.slots() + 1;
  for (auto* v : {&slot_fx_, &slot_fy_, &slot_fz_, &slot_loss_})
    if (v->size() < slots) v->resize(slots);
  if (kEnergy)
    for (auto* v : {&slot_contact_energy_, &slot_vdw_energy_})
      if (v->size() < slots) v->resize(slots);
  for (auto* v : {&slot_fx_, &slot_fy_, &slot_fz_}) (*v)[list_.padding_slot()] = 0.0;
  for (auto* v : {&next_.x, &next_.y, &next_.z, &next_.vx, &next_.vy, &next_.vz, &next_.pvx, &next_.pvy, &next_.pvz})
    v->resize(n);
  using Inputs = ForceInputs<Vdw>;
  const Inputs inputs{list_.slot_states(), slot_fx_.data(), slot_fy_.data(), slot_fz_.data(),
                      slot_loss_.data(), slot_contact_energy_.data(), slot_vdw_energy_.data(),
                      list_.offsets(), list_.column_firsts(), list_.entry_slots(), list_.named_offsets(),
                      list_.named_slots(), list_.members(), list_.slot_partners(),
                      state_.x.data(), state_.y.data(), state_.z.data(),
                      pass == Pass::step ? pvx_.data() : state_.vx.data(),
                      pass == Pass::step ? pvy_.data() : state_.vy.data(),
                      pass == Pass::step ? pvz_.data() : state_.vz.data(),
                      state_.fx.data(), state_.fy.data(), state_.fz.data(),
                      state_.wall_touching.data(),
                      vdw, derived_.contact, derived_.wall, walls_,
                      derived_.diameter, derived_.reach * derived_.reach,
                      derived_.box[0], derived_.box[1],
                      kSeparationGap_d * derived_.diameter,
                      derived_.mass * scene_.gravity, n};
  const bool parallel = n >= kParallelMin;
  // Per block, the faster form. With AVX2 or AVX-512 that is the vector form on every bench
  // scene. With SSE2 only, the scalar form wins where the branches predict (a dilute gas), so
  // each form is timed on one evaluation soon after a neighbour rebuild (the second and
  // third), and the faster runs until the next rebuild; with wider vectors such a trial would
  // only add the risk of a timing disturbed by the machine (an interrupt) picking the scalar
  // form, 2-3 times slower in a plug, until the next rebuild. The forms give the same bits,
  // so the choice, timing noise and all, changes only the speed.
  const PairLoop<Vdw, kEnergy> scalar = pair_loop<Vdw, kEnergy, double>;
  const PairLoop<Vdw, kEnergy> vector = vector_pair_loop<Vdw, kEnergy>();
  const PairKernel forced = pair_kernel();
  const bool timed = forced == PairKernel::timed_baseline || (forced == PairKernel::automatic && !wide_vectors());
  const long trial = timed ? evaluations_since_build_ : 0;
  const bool new_list = evaluations_since_build_ == 0;
  ++evaluations_since_build_;
  const std::size_t groups = list_.groups();
  auto pairs_of_block = [&](std::size_t b) {
    BlockSums sums;
    const std::size_t g0 = b * NeighbourList::kGroupsPerBlock, g1 = std::min(groups, g0 + NeighbourList::kGroupsPerBlock);
    const bool use_vector = timed ? (trial == 1 ? false : trial == 2 ? true : blocks_[b].vector != 0)
                                  : forced != PairKernel::scalar;
    const bool timing = trial == 1 || trial == 2;
    const auto started = timing ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    (use_vector ? vector : scalar)(inputs, g0, g1, sums);
    if (timing) {
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (trial == 1) blocks_[b].scalar_seconds = took;
      else blocks_[b].vector = took < blocks_[b].scalar_seconds;
    }
    // With energies, the pairs' contact energies come before the walls' in the block's sum: all
    // its pair terms here (without, the particle pass adds the losses as it goes).
    if constexpr (kEnergy)
      ordered_pair_terms<Vdw, kEnergy>(inputs, inputs.first[b * kSumBlock],
                                       inputs.first[std::min(n, (b + 1) * kSumBlock)], sums);
    blocks_[b].sums = sums;
  };

  State& s = state_;
  const DriftArrays drift{s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data(),
                          s.fx.data(), s.fy.data(), s.fz.data(),
                          list_.reference_x().data(), list_.reference_y().data(), list_.reference_z().data(),
                          s.vx.data(), s.vy.data(), s.vz.data(), next_.x.data(), next_.y.data(), next_.z.data(), next_.vx.data(), next_.vy.data(),
                          next_.vz.data(), next_.pvx.data(), next_.pvy.data(), next_.pvz.data(), scene_.dt,
                          0.5 * scene_.dt / derived_.mass};
  // A step's second half kick (not at the initial evaluation), then the next step's first.
  const KickDrift kick_drift_of = pass == Pass::step ? kick_drift_block<true>() : kick_drift_block<false>();
  auto particles_of_block_in_groups = [&](std::size_t b, auto group) {
    constexpr std::size_t kGroup = decltype(group)::value;
    const Inputs a = inputs;  // a local copy: the byte stores below cannot alias it
    BlockSums sums = blocks_[b].sums;
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    std::size_t next_term = a.first[begin];  // of the pair losses in entry order (without energies)
    for (std::size_t i = begin; i < end; ++i) {
      // The pair losses of the rows so far, every kTermRun particles (a chain of additions in
      // entry order, which the work on the particles overlaps).
      if (!kEnergy && ((i - begin) % kTermRun == 0 || i + 1 == end)) {
        const std::size_t upto = a.first[i + 1 == end ? end : i];
        double loss = sums.pair_loss;
        for (; next_term < upto; ++next_term) loss += a.loss[a.entry_slot[next_term]];
        sums.pair_loss = loss;
      }
      // i's own entries, summed by the pair loop, then minus the slots naming i, in entry
      // order, in groups of kGroup (1, 2 or 4, as the list chose); the padding names the
      // padding slot, whose force is +0.0, and x - (+0.0) is x for every x: the bits of the
      // plain sum, no branch.
      double fx = a.fx[i], fy = a.fy[i], fz = a.fz[i];
      for (std::size_t r0 = a.named_first[i]; r0 < a.named_first[i + 1]; r0 += kGroup)
        for (std::size_t r = r0; r < r0 + kGroup; ++r) {
          const std::uint32_t k = a.named[r];
          fx -= a.px[k], fy -= a.py[k], fz -= a.pz[k];
        }

      // Walls, Eq. (5): bottom pushes up (+1), top pushes down (-1).
      const double zi = a.z[i], vzi = a.pvz[i];
      double f_wall = 0;
      std::uint8_t wall_now = 0;
      if (zi < a.w.z_bottom + a.wall.radius || zi > a.w.z_top - a.wall.radius) {
        const double slip = vzi - a.w.velocity;
        if (zi < a.w.z_bottom + a.wall.radius) {
          const ForceEnergy bottom = a.wall.eval(zi, a.w.z_bottom, +1.0, slip);
          f_wall += bottom.force;
          if constexpr (kEnergy) sums.contact_energy += bottom.energy;
          sums.wall_loss += a.wall.gamma * slip * slip;
          wall_now |= 1;
        }
        if (zi > a.w.z_top - a.wall.radius) {
          const ForceEnergy top = a.wall.eval(zi, a.w.z_top, -1.0, slip);
          f_wall += top.force;
          if constexpr (kEnergy) sums.contact_energy += top.energy;
          sums.wall_loss += a.wall.gamma * slip * slip;
          wall_now |= 2;
        }
        sums.wall_power += f_wall * a.w.velocity;
      }
      // Each wall's ContactState (bits 0-1 bottom, 2-3 top): a wall contact counts when the
      // particle touches from beyond the gap (see kSeparationGap_d). Only particles touching
      // a wall now or at the last evaluation change theirs (few: the branch predicts).
      if ((wall_now | a.wall_touching[i]) != 0) {
        const std::uint8_t was_bottom = a.wall_touching[i] & 3, was_top = a.wall_touching[i] >> 2;
        const bool touch_bottom = (wall_now & 1) != 0, touch_top = (wall_now & 2) != 0;
        sums.new_wall_contacts += std::uint64_t(touch_bottom & (was_bottom == kSeparated)) +
                                  std::uint64_t(touch_top & (was_top == kSeparated));
        const bool beyond_bottom = zi > a.w.z_bottom + a.wall.radius + a.gap;
        const bool beyond_top = zi < a.w.z_top - a.wall.radius - a.gap;
        a.wall_touching[i] =
            std::uint8_t(next_contact_state<unsigned>(was_bottom, contact_now(touch_bottom, beyond_bottom)) |
                         next_contact_state<unsigned>(was_top, contact_now(touch_top, beyond_top)) << 2);
      }
      fz += f_wall - a.weight;
      a.fx[i] = fx, a.fy[i] = fy, a.fz[i] = fz;
    }
    // The second half kick, and the next step's first half kick, predictor and drift into
    // next_, while the block is in cache (a loop of its own: it vectorises).
    blocks_[b].moved = kick_drift_of(drift, begin, end);
    blocks_[b].sums = sums;
  };
  const std::size_t group = list_.named_group();
  auto particles_of_block = [&](std::size_t b) {
    if (group == 1) particles_of_block_in_groups(b, std::integral_constant<std::size_t, 1>{});
    else if (group == 2) particles_of_block_in_groups(b, std::integral_constant<std::size_t, 2>{});
    else particles_of_block_in_groups(b, std::integral_constant<std::size_t, 4>{});
  };

  // The two passes fused block by block, while the block's data are still in cache: the
  // forces on a block's particles are complete once the pairs of every block that owns an
  // entry naming them are done (list_.needed_blocks), which for most blocks are the block
  // itself and ones done just before on the same thread. The others wait: the first few
  // blocks of each thread's run (named by the run before), and the last few of the last run
  // (named across the periodic ends of x by the first blocks of the first run). A waiting
  // block is taken after its own run by the thread whose pairs it needs last (the thread
  // before, for the first blocks of a run; its own, for the last blocks of the last run),
  // when those pairs are done, as they almost always are by then (Block::pairs_done holds
  // the evaluation whose pairs are done); the rest wait for all pairs. Each block runs pairs
  // then particles into its own sums, so the bits do not depend on the thread count or on
  // which thread runs a block. The runs and their waiting blocks (`schedule`) are a function
  // of the list and the thread count: made again when either changes.
  const std::size_t chunks = parallel ? std::min(nblocks, threads_available()) : 1;
  if (new_list || chunk_first_.size() != chunks + 1) schedule(chunks);
  const long stamp = ++evaluations_;
  PhaseClock clock;
  parallel_for(chunks, parallel, [&](std::size_t c) {
    PhaseClock block_clock;
    double pair_time = 0, particle_time = 0;
    for (std::size_t b = chunk_first_[c]; b < chunk_first_[c + 1]; ++b) {
      pairs_of_block(b);
      __atomic_store_n(&blocks_[b].pairs_done, stamp, __ATOMIC_RELEASE);  // its entries' forces, for others
      block_clock.lap(pair_time);
      if (!waiting_[b]) particles_of_block(b);
      block_clock.lap(particle_time);
    }
    for (const std::uint32_t b : takes_[c]) {
      bool ready = true;
      for (const std::uint32_t* d = list_.needed_blocks_begin(b); d != list_.needed_blocks_end(b) && ready; ++d)
        ready = __atomic_load_n(&blocks_[*d].pairs_done, __ATOMIC_ACQUIRE) == stamp;
      blocks_[b].taken = ready;
      if (ready) particles_of_block(b);
    }
    block_clock.lap(particle_time);
    run_times_[c].pairs = pair_time, run_times_[c].particles = particle_time;
    run_times_[c].busy += pair_time + particle_time;
  });
  bool left = false;
  for (const auto& taken : takes_)
    for (const std::uint32_t b : taken) left |= !blocks_[b].taken;
  if (left)
    parallel_for(nblocks, parallel, [&](std::size_t b) {
      if (waiting_[b] && !blocks_[b].taken) particles_of_block(b);
    });
  // The wall time, shared out in proportion to the threads' time in each pass.
  double pair_time = 0, particle_time = 0, wall_time = 0;
  double busiest = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    pair_time += run_times_[c].pairs, particle_time += run_times_[c].particles;
    busiest = std::max(busiest, run_times_[c].pairs + run_times_[c].particles);
  }
  timers_.busiest_thread += busiest;
  timers_.mean_thread += (pair_time + particle_time) / double(chunks);
  clock.lap(wall_time);
  const double pair_share = pair_time + particle_time > 0 ? pair_time / (pair_time + particle_time) : 0.5;
  timers_.pairs += pair_share * wall_time;
  timers_.particles += (1.0 - pair_share) * wall_time;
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
