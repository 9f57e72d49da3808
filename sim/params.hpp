// What follows from the scene: mass, dampings, contact times, H_shift, the well depth...
// (PHYSICS.md "Parameters" and "Forces"). Computed once at start-up.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "sim/pair_laws.hpp"
#include "sim/scene.hpp"

namespace vdwgran {

struct Derived {
  long n_particles;
  double diameter, mass;                        // m, kg
  double box[3];                                // Lx, Ly, Lz, m
  double m_eff_pair, m_eff_wall;                // kg: m/2 for a pair, m against a wall
  double gamma_pair, gamma_wall;                // kg/s, from the restitution
  double contact_time_pair, contact_time_wall;  // s
  double hamaker_shift;                         // H_shift, J (zero unless the shifted law)
  double shift_scale;                           // H_shift / H as used
  double cutoff;                                // h_c, m
  double reach;                                 // d + h_c: farthest centres with a force, m
  double well_depth;                            // J, |U_vdw| at contact of the active law
  double capture_speed;                         // m/s, relative speed below which a pair sticks
  double escape_speed;                          // m/s, relative speed that just escapes the well
  double omega;                                 // 2 pi nu, rad/s
  double wall_peak_speed;                       // 2 pi nu A, m/s
  double dt_stability;                          // 2 / omega_0, s: one pair
  double dt_limit;                              // t_c / 10, s: what a scene may take
  double filling_fraction;                      // from N and the box

  ContactLaw contact;
  WallLaw wall;
  VdwLaw vdw;  // the scene's van der Waals law

  // Name, value, unit: the quantities written to /parameters/derived and printed by `info`.
  std::vector<std::pair<std::string, double>> table() const;
};

// gamma = 2 sqrt(k m_eff) (-ln eps) / sqrt(pi^2 + ln^2 eps): the linear spring-dashpot
// whose restitution is eps (PHYSICS.md "Damping from restitution").
double restitution_to_damping(double restitution, double stiffness, double m_eff);
// t_c = pi / sqrt(k/m_eff - (gamma / 2 m_eff)^2).
double contact_time(double stiffness, double gamma, double m_eff);

// The vdW potential energy released from the cutoff to contact, integral_0^h_c |f(h)| dh,
// by GSL quadrature of the force law (used for shift_scale = "energy").
double hamaker_well_energy_quadrature(double hamaker, double diameter, double saturation,
                                      double cutoff);
double shifted_well_energy_quadrature(double hamaker_shift, double diameter, double shift_c,
                                      double cutoff);
// The closed forms of the same integrals (the tests compare the two).
double hamaker_well_energy_closed(double hamaker, double diameter, double saturation,
                                  double cutoff);
double shifted_well_energy_closed(double hamaker_shift, double diameter, double shift_c,
                                  double cutoff);

// The number of particles a scene asks for: count, or round(phi V / v_particle).
long particle_count(const Scene& s);

// What one process can hold; the scene parser refuses more (scene.cpp).
inline constexpr long kMaxParticles = 100000000;            // the bound of particles.count
inline constexpr double kMaxNeighbourCells = 4294967295.0;  // cell indices are 32-bit
// The cells of the neighbour grid (edge 1 + vdw.cutoff_d + run.skin_d), at most.
double neighbour_cells(const Scene& s);
// Bytes a run of the scene needs, about: per particle (state, neighbour list and its transposed
// copy, trajectory buffer, measured on dense and dilute scenes, with a margin) plus per cell. `run`
// compares it with the memory the process may use before allocating anything.
double memory_estimate_bytes(const Scene& s);

Derived derive(const Scene& s);

}  // namespace vdwgran
