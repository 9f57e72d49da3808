#include "sim/simulation.hpp"

#include <cmath>
#include <sstream>

#include "sim/error.hpp"
#include "sim/hash.hpp"
#include "sim/init.hpp"

namespace vdwgran {

Simulation::Simulation(const Scene& scene)
    : scene_(scene),
      derived_(derive(scene)),
      drive_(scene),
      state_(initial_state(scene, derived_)),
      list_(PeriodicBox{derived_.box[0], derived_.box[1]}, derived_.reach, scene.skin_d * scene.diameter) {
  const std::size_t n = state_.size();
  for (auto* v : {&pvx_, &pvy_, &pvz_, &u_contact_, &u_vdw_, &overlap_}) v->assign(n, 0.0);
  contacts_.assign(n, 0);
  walls_ = drive_.at(0.0);
  list_.build(state_);
  pvx_ = state_.vx, pvy_ = state_.vy, pvz_ = state_.vz;
  evaluate(Pass::initial, true);
  initial_energy_ = mechanical_energy();
}

Simulation::Simulation(const Scene& scene, State state, const State& list_reference,
                       const std::vector<std::uint8_t>& touching, long list_builds, double initial_energy)
    : scene_(scene),
      derived_(derive(scene)),
      drive_(scene),
      state_(std::move(state)),
      list_(PeriodicBox{derived_.box[0], derived_.box[1]}, derived_.reach, scene.skin_d * scene.diameter),
      initial_energy_(initial_energy) {
  const std::size_t n = state_.size();
  for (auto* v : {&pvx_, &pvy_, &pvz_, &u_contact_, &u_vdw_, &overlap_}) v->assign(n, 0.0);
  contacts_.assign(n, 0);
  walls_ = drive_.at(time());
  list_.restore(list_reference, touching, list_builds);
}

// One step of velocity Verlet, t -> t + dt:
//   1. first half kick and drift: v(t+dt/2) = v(t) + dt/2 f(t)/m, x(t+dt) = x(t) + dt v(t+dt/2);
//   2. walls at t + dt;
//   3. neighbour list rebuilt if some particle moved more than half the skin;
//   4. forces at t + dt, then the second half kick v(t+dt) = v(t+dt/2) + dt/2 f(t+dt)/m,
//      and the energy books (trapezoid rule).
// The dashpots need v(t+dt), which the second kick only gives after the forces: they use the
// predictor v~(t+dt) = v(t+dt/2) + dt/2 f(t)/m = v(t) + dt f(t)/m (the scheme LAMMPS and most
// DEM codes use, with the half step made explicit), whose error is O(dt^2 df/dt) per step.
void Simulation::step(bool with_energy) {
  kick_drift();
  ++state_.step;
  walls_ = drive_.at(time());
  if (list_.needs_rebuild(state_)) list_.build(state_);
  evaluate(Pass::step, with_energy);
}

void Simulation::kick_drift() {
  const std::size_t n = state_.size();
  const double dt = scene_.dt, half = 0.5 * dt / derived_.mass;
  const double lx = derived_.box[0], ly = derived_.box[1];
  State& s = state_;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    s.vx[i] += half * s.fx[i];
    s.vy[i] += half * s.fy[i];
    s.vz[i] += half * s.fz[i];
    pvx_[i] = s.vx[i] + half * s.fx[i];
    pvy_[i] = s.vy[i] + half * s.fy[i];
    pvz_[i] = s.vz[i] + half * s.fz[i];
    double x = s.x[i] + dt * s.vx[i], y = s.y[i] + dt * s.vy[i];
    if (x >= lx) x -= lx;
    else if (x < 0) x += lx;
    if (y >= ly) y -= ly;
    else if (y < 0) y += ly;
    s.x[i] = x, s.y[i] = y;
    s.z[i] += dt * s.vz[i];
  }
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
      with_energy ? evaluate_with<VdwOff, true>(VdwOff{}, pass) : evaluate_with<VdwOff, false>(VdwOff{}, pass);
      break;
  }
  energies_current_ = with_energy;
}

// The one pair loop. For each particle i, in parallel: the sum over its neighbours j of the
// contact law (h < 0) or the van der Waals law (h >= 0), then its walls and gravity, then its
// second half kick and books. Each i only writes its own entries, and sums in list order.
template <class Vdw, bool kEnergy>
void Simulation::evaluate_with(const Vdw& vdw, Pass pass) {
  const std::size_t n = state_.size();
  const double d = derived_.diameter, reach2 = derived_.reach * derived_.reach;
  const double lx = derived_.box[0], ly = derived_.box[1];
  const double dt = scene_.dt, half = 0.5 * dt / derived_.mass, weight = derived_.mass * scene_.gravity;
  const ContactLaw contact = derived_.contact;
  const WallLaw wall = derived_.wall;
  const WallState w = walls_;
  const bool stepping = pass == Pass::step;
  State& s = state_;

#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = s.x[i], yi = s.y[i], zi = s.z[i];
    const double vxi = pvx_[i], vyi = pvy_[i], vzi = pvz_[i];
    double fx = 0, fy = 0, fz = 0, u_c = 0, u_v = 0, power_loss = 0, worst = 0;
    std::uint32_t touching_now = 0, new_contacts = 0;
    const std::uint32_t* nb = list_.neighbours(i);
    std::uint8_t* was = list_.touching(i);
    const std::uint32_t count = list_.count(i);
    for (std::uint32_t k = 0; k < count; ++k) {
      const std::uint32_t j = nb[k];
      const double dx = PeriodicBox::wrap_delta(s.x[j] - xi, lx);
      const double dy = PeriodicBox::wrap_delta(s.y[j] - yi, ly);
      const double dz = s.z[j] - zi;
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= reach2) {
        was[k] = 0;
        continue;
      }
      const double r = std::sqrt(r2), inv = 1.0 / r;
      const double nx = dx * inv, ny = dy * inv, nz = dz * inv, h = r - d;
      double f;
      if (h < 0.0) {
        const double vn = (pvx_[j] - vxi) * nx + (pvy_[j] - vyi) * ny + (pvz_[j] - vzi) * nz;
        const ForceEnergy c = contact.eval(-h, vn);
        f = c.force;
        power_loss += 0.5 * contact.dissipation_rate(vn);  // half of the pair's loss to each side
        if (!was[k] && j > i) ++new_contacts;
        was[k] = 1;
        if constexpr (kEnergy) {
          u_c += 0.5 * c.energy;
          u_v += 0.5 * vdw.eval(h).energy;
          if (j > i) ++touching_now;
          worst = std::max(worst, -h);
        }
      } else {
        const ForceEnergy v = vdw.eval(h);
        f = v.force;
        was[k] = 0;
        if constexpr (kEnergy) u_v += 0.5 * v.energy;
      }
      fx += f * nx;
      fy += f * ny;
      fz += f * nz;
    }

    // Walls, Eq. (5): bottom pushes up (+1), top pushes down (-1).
    double f_wall = 0;
    std::uint8_t wall_now = 0;
    if (zi < w.z_bottom + wall.radius) {
      const ForceEnergy b = wall.eval(zi, w.z_bottom, +1.0, vzi - w.velocity);
      f_wall += b.force;
      if constexpr (kEnergy) u_c += b.energy;
      power_loss += wall.gamma * (vzi - w.velocity) * (vzi - w.velocity);
      wall_now |= 1;
    }
    if (zi > w.z_top - wall.radius) {
      const ForceEnergy t = wall.eval(zi, w.z_top, -1.0, vzi - w.velocity);
      f_wall += t.force;
      if constexpr (kEnergy) u_c += t.energy;
      power_loss += wall.gamma * (vzi - w.velocity) * (vzi - w.velocity);
      wall_now |= 2;
    }
    fz += f_wall - weight;
    s.fx[i] = fx, s.fy[i] = fy, s.fz[i] = fz;

    const double wall_power = f_wall * w.velocity;
    if (stepping) {
      s.vx[i] += half * fx;
      s.vy[i] += half * fy;
      s.vz[i] += half * fz;
      s.wall_work[i] += 0.5 * dt * (s.wall_power_prev[i] + wall_power);
      s.dissipated[i] += 0.5 * dt * (s.dissipation_prev[i] + power_loss);
      s.collisions[i] += new_contacts;
      s.wall_collisions[i] += std::uint64_t((wall_now & ~s.wall_touching[i] & 1) != 0) +
                              std::uint64_t((wall_now & ~s.wall_touching[i] & 2) != 0);
    }
    s.wall_power_prev[i] = wall_power;
    s.dissipation_prev[i] = power_loss;
    s.wall_touching[i] = wall_now;
    if constexpr (kEnergy) {
      u_contact_[i] = u_c;
      u_vdw_[i] = u_v;
      contacts_[i] = touching_now;
      overlap_[i] = worst;
    }
  }
}

double Simulation::mechanical_energy() const {
  Thermo t = thermo();
  return t.kinetic_energy + t.contact_energy + t.vdw_energy + t.gravity_energy;
}

Thermo Simulation::thermo() const {
  if (!energies_current_) throw std::logic_error("Simulation::thermo: energies not evaluated at this step");
  const State& s = state_;
  Thermo t{};
  t.step = s.step;
  t.time = time();
  double v2 = 0, zsum = 0, worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {  // in particle order: independent of threads
    v2 += s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
    zsum += s.z[i];
    t.contact_energy += u_contact_[i];
    t.vdw_energy += u_vdw_[i];
    t.wall_work += s.wall_work[i];
    t.dissipated_energy += s.dissipated[i];
    t.contacts += contacts_[i];
    t.collisions += s.collisions[i];
    t.wall_collisions += s.wall_collisions[i];
    worst = std::max(worst, overlap_[i]);
  }
  t.kinetic_energy = 0.5 * derived_.mass * v2;
  t.gravity_energy = derived_.mass * scene_.gravity * zsum;
  double e = t.kinetic_energy + t.contact_energy + t.vdw_energy + t.gravity_energy;
  t.balance_residual = (e - initial_energy_) - (t.wall_work - t.dissipated_energy);
  t.wall_z = walls_.z_bottom;
  t.amplitude_d = walls_.amplitude_d;
  t.max_overlap_d = worst / derived_.diameter;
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
        os << "step " << s.step << ": particle " << i << " has " << names[k] << " = " << q[k]
           << " (not finite); the time step run.dt = " << scene_.dt << " s may be too large";
        throw SimulationError(os.str());
      }
    if (s.z[i] < walls_.z_bottom - r || s.z[i] > walls_.z_top + r) {
      std::ostringstream os;
      os << "step " << s.step << ": particle " << i << " left the box through a wall: z = " << s.z[i]
         << " m, walls at " << walls_.z_bottom << " and " << walls_.z_top << " m";
      throw SimulationError(os.str());
    }
  }
}

std::string Simulation::state_hash() const {
  Fnv1a h;
  h.add_value(state_.step);
  for (const auto* v : {&state_.x, &state_.y, &state_.z, &state_.vx, &state_.vy, &state_.vz}) h.add(*v);
  return h.hex();
}

}  // namespace vdwgran
