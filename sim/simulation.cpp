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
  pvx_ = state_.vx, pvy_ = state_.vy, pvz_ = state_.vz;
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
  for (auto* v : {&pvx_, &pvy_, &pvz_}) v->assign(state_.size(), 0.0);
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
    if (x < 0.0)
      x += lx;
    else if (x >= lx)
      x -= lx;
    if (y < 0.0)
      y += ly;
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

// First half kick and drift; returns the largest squared displacement since the last
// neighbour-list build.
double Simulation::kick_drift() {
  const std::size_t n = state_.size();
  const double dt = scene_.dt, half = 0.5 * dt / derived_.mass;
  const double *__restrict rx = list_.reference_x().data(), *__restrict ry = list_.reference_y().data(),
                           *__restrict rz = list_.reference_z().data();
  double *__restrict x = state_.x.data(), *__restrict y = state_.y.data(), *__restrict z = state_.z.data();
  double *__restrict vx = state_.vx.data(), *__restrict vy = state_.vy.data(), *__restrict vz = state_.vz.data();
  const double *__restrict fx = state_.fx.data(), *__restrict fy = state_.fy.data(),
                           *__restrict fz = state_.fz.data();
  double* __restrict pvx = pvx_.data(), * __restrict pvy = pvy_.data(), * __restrict pvz = pvz_.data();
  const std::size_t nblocks = blocks_.size();
  if (block_moved_.size() != nblocks) block_moved_.resize(nblocks);
  double* const block_moved = block_moved_.data();
  parallel_for(nblocks, n >= kParallelMin, [&](std::size_t b) {
    double worst = 0;
    for (std::size_t i = b * kSumBlock; i < std::min(n, (b + 1) * kSumBlock); ++i) {
      vx[i] += half * fx[i];
      vy[i] += half * fy[i];
      vz[i] += half * fz[i];
      pvx[i] = vx[i] + half * fx[i];
      pvy[i] = vy[i] + half * fy[i];
      pvz[i] = vz[i] + half * fz[i];
      x[i] += dt * vx[i];  // not wrapped here: see wrap_positions
      y[i] += dt * vy[i];
      z[i] += dt * vz[i];
      const double dx = x[i] - rx[i], dy = y[i] - ry[i], dz = z[i] - rz[i];
      const double moved = dx * dx + dy * dy + dz * dz;
      worst = moved > worst ? moved : worst;
    }
    block_moved[b] = worst;
  });
  double worst = 0;
  for (std::size_t b = 0; b < nblocks; ++b) worst = std::max(worst, block_moved[b]);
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
//   pairs:     the one pair loop. For each listed pair (i < j): the contact law (h < 0) or the
//              van der Waals law (h >= 0); the force on i is stored in the pair's entry and
//              added to i's sum over its own entries.
//   particles: each particle subtracts the forces of the entries that name it (in the list's
//              fixed order), adds its walls and gravity, and takes its second half kick.
// Each particle writes only its own slots and entries, and the losses, powers and counts are
// summed per block in slot order: the bits do not depend on the thread count.
template <class Vdw, bool kEnergy>
void Simulation::evaluate_with(const Vdw& vdw, Pass pass) {
  const std::size_t n = state_.size(), nblocks = blocks_.size();
  const double d = derived_.diameter, reach2 = derived_.reach * derived_.reach;
  const double lx = derived_.box[0], ly = derived_.box[1];
  const double half = 0.5 * scene_.dt / derived_.mass, weight = derived_.mass * scene_.gravity;
  const ContactLaw contact = derived_.contact;
  const WallLaw wall = derived_.wall;
  const WallState w = walls_;
  const bool kick = pass == Pass::step;
  if (pair_force_.size() < 3 * list_.entries()) pair_force_.resize(3 * list_.entries());
  // Raw pointers in locals: the compiler may then keep them in registers across the stores
  // (a store through std::uint8_t* could otherwise alias anything).
  std::uint8_t* const was =
      list_.touching().data();  // per entry: in contact at the last evaluation
  double* const pf = pair_force_.data();
  const std::uint32_t* const first = list_.offsets();
  const std::uint32_t* const partner = list_.partners();
  const std::uint32_t* const rev_first = list_.reverse_offsets();
  const std::uint32_t* const rev_entry = list_.reverse_entries();
  const double *const x = state_.x.data(), *const y = state_.y.data(), *const z = state_.z.data();
  const double *const pvx = pvx_.data(), *const pvy = pvy_.data(), *const pvz = pvz_.data();
  double *const vx = state_.vx.data(), *const vy = state_.vy.data(), *const vz = state_.vz.data();
  double *const fxs = state_.fx.data(), *const fys = state_.fy.data(),
                *const fzs = state_.fz.data();
  std::uint8_t* const wall_touching = state_.wall_touching.data();
  BlockSums* const blocks = blocks_.data();
  PhaseClock clock;

  const bool parallel = n >= kParallelMin;
  parallel_for(nblocks, parallel, [&](std::size_t b) {
    BlockSums sums;
    for (std::size_t i = b * kSumBlock; i < std::min(n, (b + 1) * kSumBlock); ++i) {
      const double xi = x[i], yi = y[i], zi = z[i];
      const double vxi = pvx[i], vyi = pvy[i], vzi = pvz[i];
      double fx = 0, fy = 0, fz = 0;  // i's own entries; the particle pass adds the reverse ones
      for (std::size_t k = first[i]; k < first[i + 1]; ++k) {  // k: the entry of pair (i, j)
        const std::uint32_t j = partner[k];
        const double dx = PeriodicBox::wrap_delta(x[j] - xi, lx);
        const double dy = PeriodicBox::wrap_delta(y[j] - yi, ly);
        const double dz = z[j] - zi;
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= reach2) {  // listed (within reach + skin) but beyond the interaction range
          was[k] = 0;
          pf[3 * k] = pf[3 * k + 1] = pf[3 * k + 2] = 0.0;
          continue;
        }
        const double r = std::sqrt(r2), inv = 1.0 / r;
        const double nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - d;
        const bool touch = h < 0.0;
        const double vn = (pvx[j] - vxi) * nx + (pvy[j] - vyi) * ny + (pvz[j] - vzi) * nz;
        const ForceEnergy c = contact.eval(-h, vn);
        const ForceEnergy v = vdw.eval(h);
        // Selects, not branches: contact or not is random from one entry to the next.
        const double f = touch ? c.force : v.force;
        sums.pair_loss += touch ? contact.dissipation_rate(vn) : 0.0;
        sums.new_contacts += std::uint64_t(touch & !was[k]);
        was[k] = touch;
        if constexpr (kEnergy) {
          sums.contact_energy += touch ? c.energy : 0.0;
          sums.vdw_energy += v.energy;
          sums.contacts += std::uint64_t(touch);
          sums.max_overlap = std::max(sums.max_overlap, -h);
        }
        pf[3 * k] = f * nx;
        pf[3 * k + 1] = f * ny;
        pf[3 * k + 2] = f * nz;
        fx += pf[3 * k], fy += pf[3 * k + 1], fz += pf[3 * k + 2];
      }
      fxs[i] = fx, fys[i] = fy, fzs[i] = fz;
    }
    blocks[b] = sums;
  });
  clock.lap(timers_.pairs);

  parallel_for(nblocks, parallel, [&](std::size_t b) {
    BlockSums sums = blocks[b];
    for (std::size_t i = b * kSumBlock; i < std::min(n, (b + 1) * kSumBlock); ++i) {
      double fx = fxs[i], fy = fys[i], fz = fzs[i];
      for (std::size_t r = rev_first[i]; r < rev_first[i + 1]; ++r) {
        const std::size_t k = rev_entry[r];
        fx -= pf[3 * k], fy -= pf[3 * k + 1], fz -= pf[3 * k + 2];
      }

      // Walls, Eq. (5): bottom pushes up (+1), top pushes down (-1).
      const double zi = z[i], vzi = pvz[i];
      double f_wall = 0;
      std::uint8_t wall_now = 0;
      if (zi < w.z_bottom + wall.radius || zi > w.z_top - wall.radius) {
        const double slip = vzi - w.velocity;
        if (zi < w.z_bottom + wall.radius) {
          const ForceEnergy bottom = wall.eval(zi, w.z_bottom, +1.0, slip);
          f_wall += bottom.force;
          if constexpr (kEnergy) sums.contact_energy += bottom.energy;
          sums.wall_loss += wall.gamma * slip * slip;
          wall_now |= 1;
        }
        if (zi > w.z_top - wall.radius) {
          const ForceEnergy top = wall.eval(zi, w.z_top, -1.0, slip);
          f_wall += top.force;
          if constexpr (kEnergy) sums.contact_energy += top.energy;
          sums.wall_loss += wall.gamma * slip * slip;
          wall_now |= 2;
        }
        sums.wall_power += f_wall * w.velocity;
      }
      sums.new_wall_contacts += std::uint64_t((wall_now & ~wall_touching[i] & 1) != 0) +
                                std::uint64_t((wall_now & ~wall_touching[i] & 2) != 0);
      wall_touching[i] = wall_now;
      fz += f_wall - weight;
      fxs[i] = fx, fys[i] = fy, fzs[i] = fz;
      if (kick) {
        vx[i] += half * fx;
        vy[i] += half * fy;
        vz[i] += half * fz;
      }
    }
    blocks[b] = sums;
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
