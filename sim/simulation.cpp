#include "sim/simulation.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "sim/error.hpp"
#include "sim/hash.hpp"
#include "sim/init.hpp"

namespace vdwgran {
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
  state_.permute(list_.spatial_order(state_));
  list_.build(state_);
  evaluate(Pass::initial, true);
  initial_energy_ = mechanical_energy();
}

Simulation::Simulation(const Scene& scene, State state, const State& list_reference,
                       const std::vector<std::uint8_t>& touching, long list_builds,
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
  list_.restore(list_reference, touching, list_builds);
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
  const double moved_sq = kick_drift();
  ++state_.step;
  walls_ = drive_.at(time());
  clock.lap(timers_.integration);
  const double skin = scene_.skin_d * scene_.diameter;
  if (moved_sq > 0.25 * skin * skin) {
    wrap_positions();
    const std::vector<std::uint32_t> order = list_.spatial_order(state_);
    state_.permute(order);
    for (auto* v : {&pvx_, &pvy_, &pvz_}) State::permute_array(*v, order);
    list_.build(state_, &order);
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

// First half kick and drift, and the dashpot predictor; returns the largest squared
// displacement since the last neighbour-list build.
double Simulation::kick_drift() {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  if (block_moved_.size() != nblocks) block_moved_.resize(nblocks);
  for (auto* v : {&pvx_, &pvy_, &pvz_}) v->resize(n);
  struct Arrays {
    const double *rx, *ry, *rz, *fx, *fy, *fz;
    double *x, *y, *z, *vx, *vy, *vz, *pvx, *pvy, *pvz, *block_moved;
  } const arrays{list_.reference_x().data(), list_.reference_y().data(), list_.reference_z().data(),
                 state_.fx.data(), state_.fy.data(), state_.fz.data(),
                 state_.x.data(), state_.y.data(), state_.z.data(),
                 state_.vx.data(), state_.vy.data(), state_.vz.data(),
                 pvx_.data(), pvy_.data(), pvz_.data(), block_moved_.data()};
  const double dt = scene_.dt, half = 0.5 * dt / derived_.mass;
  parallel_for(nblocks, n >= kParallelMin, [&](std::size_t b) {
    const Arrays a = arrays;  // local copies: the loop's stores cannot alias them
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    double worst = 0;
    // The max of non-negative numbers is exact in any order: vectorising it changes no bit.
#pragma omp simd reduction(max : worst)
    for (std::size_t i = begin; i < end; ++i) {
      a.vx[i] += half * a.fx[i];
      a.vy[i] += half * a.fy[i];
      a.vz[i] += half * a.fz[i];
      a.pvx[i] = a.vx[i] + half * a.fx[i];
      a.pvy[i] = a.vy[i] + half * a.fy[i];
      a.pvz[i] = a.vz[i] + half * a.fz[i];
      a.x[i] += dt * a.vx[i];  // not wrapped here: see wrap_positions
      a.y[i] += dt * a.vy[i];
      a.z[i] += dt * a.vz[i];
      const double dx = a.x[i] - a.rx[i], dy = a.y[i] - a.ry[i], dz = a.z[i] - a.rz[i];
      const double moved = dx * dx + dy * dy + dz * dz;
      worst = moved > worst ? moved : worst;
    }
    a.block_moved[b] = worst;
  });
  double worst = 0;
  for (std::size_t b = 0; b < nblocks; ++b) worst = std::max(worst, block_moved_[b]);
  return worst;
}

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
}

// The force evaluation, in two passes, each in parallel over fixed blocks of slots:
//   pairs:     the one pair loop, over the list's entries (pairs i < j) of a block's rows: the
//              contact law (h < 0) or the van der Waals law (h >= 0); the force on i is stored
//              in the pair's entry.
//   particles: each particle adds the forces of its own entries and subtracts those of the
//              entries that name it (both in the list's fixed order), adds its walls and
//              gravity, and takes its second half kick.
// The dashpots see the predicted velocities v~ = v(t+dt/2) + dt/2 f(t)/m (see `step`), which
// kick_drift stores (once per particle: a dense plug lists five or more pairs per particle);
// the initial evaluation uses v(0). Each particle writes only its own slots and entries, and
// the losses, powers and counts are summed per block in slot and entry order: the bits do not
// depend on the thread count.
template <class Vdw, bool kEnergy>
void Simulation::evaluate_with(const Vdw& vdw, Pass pass) {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  if (pair_force_.size() < 3 * list_.entries()) pair_force_.resize(3 * list_.entries());
  // Everything the loops read, copied into a local in each block: a store through
  // std::uint8_t* could otherwise alias anything, and the compiler would reload every pointer
  // and constant after each such store.
  struct Inputs {
    std::uint8_t* was;  // per entry: in contact at the last evaluation
    double* pf;         // per entry: the force on its lower slot
    const std::uint32_t *first, *owner, *partner, *inc_first, *inc;
    const double *x, *y, *z, *pvx, *pvy, *pvz;
    double *vx, *vy, *vz, *fx, *fy, *fz;
    std::uint8_t* wall_touching;
    BlockSums* blocks;
    Vdw vdw;
    ContactLaw contact;
    WallLaw wall;
    WallState w;
    double d, reach2, lx, ly;
    double half;    // dt / 2m: the second half kick, and the dashpots' predictor
    double weight;  // m g
    bool kick;      // a step (not the initial evaluation): take the second half kick
  } const inputs{list_.touching().data(), pair_force_.data(), list_.offsets(), list_.owners(),
                 list_.partners(), list_.incidence_offsets(), list_.incidences(),
                 state_.x.data(), state_.y.data(), state_.z.data(),
                 pass == Pass::step ? pvx_.data() : state_.vx.data(),
                 pass == Pass::step ? pvy_.data() : state_.vy.data(),
                 pass == Pass::step ? pvz_.data() : state_.vz.data(),
                 state_.vx.data(), state_.vy.data(), state_.vz.data(),
                 state_.fx.data(), state_.fy.data(), state_.fz.data(),
                 state_.wall_touching.data(), blocks_.data(),
                 vdw, derived_.contact, derived_.wall, walls_,
                 derived_.diameter, derived_.reach * derived_.reach,
                 derived_.box[0], derived_.box[1],
                 0.5 * scene_.dt / derived_.mass, derived_.mass * scene_.gravity,
                 pass == Pass::step};
  PhaseClock clock;

  const bool parallel = n >= kParallelMin;
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    const Inputs a = inputs;
    BlockSums sums;
    const std::size_t end = a.first[std::min(n, (b + 1) * kSumBlock)];
    for (std::size_t k = a.first[b * kSumBlock]; k < end; ++k) {  // k: the entry of pair (i, j)
      const std::uint32_t i = a.owner[k], j = a.partner[k];
      const double dx = PeriodicBox::wrap_delta(a.x[j] - a.x[i], a.lx);
      const double dy = PeriodicBox::wrap_delta(a.y[j] - a.y[i], a.ly);
      const double dz = a.z[j] - a.z[i];
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= a.reach2) {  // listed (within reach + skin) but beyond the interaction range
        a.was[k] = 0;
        a.pf[3 * k] = a.pf[3 * k + 1] = a.pf[3 * k + 2] = 0.0;
        continue;
      }
      const double r = std::sqrt(r2), inv = 1.0 / r;
      const double nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - a.d;
      const bool touch = h < 0.0;
      const double dvx = a.pvx[j] - a.pvx[i], dvy = a.pvy[j] - a.pvy[i], dvz = a.pvz[j] - a.pvz[i];
      const double vn = dvx * nx + dvy * ny + dvz * nz;
      const ForceEnergy c = a.contact.eval(-h, vn);
      const ForceEnergy v = a.vdw.eval(h);
      // Selects, not branches: contact or not is random from one entry to the next.
      const double f = touch ? c.force : v.force;
      sums.pair_loss += touch ? a.contact.dissipation_rate(vn) : 0.0;
      sums.new_contacts += std::uint64_t(touch & !a.was[k]);
      a.was[k] = touch;
      if constexpr (kEnergy) {
        sums.contact_energy += touch ? c.energy : 0.0;
        sums.vdw_energy += v.energy;
        sums.contacts += std::uint64_t(touch);
        sums.max_overlap = std::max(sums.max_overlap, -h);
      }
      a.pf[3 * k] = f * nx;
      a.pf[3 * k + 1] = f * ny;
      a.pf[3 * k + 2] = f * nz;
    }
    a.blocks[b] = sums;
  });
  clock.lap(timers_.pairs);

  parallel_for(nblocks, parallel, [&](std::size_t b) {
    const Inputs a = inputs;
    BlockSums sums = a.blocks[b];
    const std::size_t begin = b * kSumBlock, end = std::min(n, begin + kSumBlock);
    for (std::size_t i = begin; i < end; ++i) {
      double fx = 0, fy = 0, fz = 0;
      for (std::size_t r = a.inc_first[i]; r < a.inc_first[i + 1]; ++r) {
        // +pf for i's own entries, -pf for those naming i: x + (-1 * p) is x - p exactly.
        const std::uint32_t e = a.inc[r];
        const std::size_t k = e & ~NeighbourList::kReverse;
        const double sign = e & NeighbourList::kReverse ? -1.0 : 1.0;
        fx += sign * a.pf[3 * k], fy += sign * a.pf[3 * k + 1], fz += sign * a.pf[3 * k + 2];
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
      sums.new_wall_contacts += std::uint64_t((wall_now & ~a.wall_touching[i] & 1) != 0) +
                                std::uint64_t((wall_now & ~a.wall_touching[i] & 2) != 0);
      a.wall_touching[i] = wall_now;
      fz += f_wall - a.weight;
      a.fx[i] = fx, a.fy[i] = fy, a.fz[i] = fz;
      if (a.kick) {
        a.vx[i] += a.half * fx;
        a.vy[i] += a.half * fy;
        a.vz[i] += a.half * fz;
      }
    }
    a.blocks[b] = sums;
  });
  clock.lap(timers_.particles);
}

// Totals of the blocks in block order, then the books: W += dt/2 (P(t) + P(t+dt)), the same
// for the dashpot losses; new contacts are counted only when stepping.
void Simulation::close_books(Pass pass) {
  BlockSums total;
  for (const BlockSums& b : blocks_) {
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

void Simulation::check_state() const {
  const State& s = state_;
  const double r = 0.5 * derived_.diameter;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double q[6] = {s.x[i], s.y[i], s.z[i], s.vx[i], s.vy[i], s.vz[i]};
    const char* names[6] = {"x", "y", "z", "vx", "vy", "vz"};
    for (int k = 0; k < 6; ++k)
      if (!std::isfinite(q[k])) {
        std::ostringstream os;
        os << "step " << s.step << ": particle " << s.id[i] << " has " << names[k] << " = " << q[k]
           << " (not finite); the time step run.dt = " << scene_.dt << " s may be too large";
        throw SimulationError(os.str());
      }
    if (s.z[i] < walls_.z_bottom - r || s.z[i] > walls_.z_top + r) {
      std::ostringstream os;
      os << "step " << s.step << ": particle " << s.id[i]
         << " left the box through a wall: z = " << s.z[i] << " m, walls at " << walls_.z_bottom
         << " and " << walls_.z_top << " m";
      throw SimulationError(os.str());
    }
  }
}

std::string Simulation::state_hash() const {
  Fnv1a h;
  h.add_value(state_.step);
  const std::vector<std::uint32_t> slot = state_.slots();
  for (const auto* v : {&state_.x, &state_.y, &state_.z, &state_.vx, &state_.vy, &state_.vz})
    for (std::uint32_t k : slot) h.add_value((*v)[k]);  // in particle-id order
  return h.hex();
}

}  // namespace vdwgran
