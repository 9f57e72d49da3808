#include "sim/params.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <variant>

#include "sim/error.hpp"

namespace vdwgran {
namespace {

// integral_a^b f(h) dh by adaptive Gauss-Kronrod (GSL qags), relative tolerance 1e-12.
template <class F>
double integrate(F f, double a, double b) {
  gsl_integration_workspace* w = gsl_integration_workspace_alloc(1000);
  gsl_function g;
  g.function = [](double x, void* p) { return (*static_cast<F*>(p))(x); };
  g.params = &f;
  double result = 0, error = 0;
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  int status = gsl_integration_qags(&g, a, b, 0.0, 1e-12, 1000, w, &result, &error);
  gsl_set_error_handler(old);
  gsl_integration_workspace_free(w);
  if (status != GSL_SUCCESS && status != GSL_EROUND)
    throw InputError(std::string("vdW energy quadrature failed: ") + gsl_strerror(status));
  return result;
}

}  // namespace

double restitution_to_damping(double restitution, double stiffness, double m_eff) {
  double l = std::log(restitution);
  return 2.0 * std::sqrt(stiffness * m_eff) * (-l) / std::sqrt(M_PI * M_PI + l * l);
}

double contact_time(double stiffness, double gamma, double m_eff) {
  double g = gamma / (2.0 * m_eff);
  return M_PI / std::sqrt(stiffness / m_eff - g * g);
}

double hamaker_well_energy_quadrature(double hamaker, double diameter, double saturation,
                                      double cutoff) {
  VdwHamaker law{hamaker * diameter / 24.0, saturation, cutoff};
  auto f = [&](double h) { return law.eval(h).force; };
  return integrate(f, 0.0, saturation) + integrate(f, saturation, cutoff);
}

double shifted_well_energy_quadrature(double hamaker_shift, double diameter, double shift_c,
                                      double cutoff) {
  VdwShifted law{hamaker_shift * diameter / 24.0, diameter / shift_c, cutoff};
  return integrate([&](double h) { return law.eval(h).force; }, 0.0, cutoff);
}

// H d / 24 [ (1/h0 - 1/h_c) + h0 / h0^2 ]: the 1/h^2 tail plus the saturated plateau.
double hamaker_well_energy_closed(double hamaker, double diameter, double saturation,
                                  double cutoff) {
  return hamaker * diameter / 24.0 * (2.0 / saturation - 1.0 / cutoff);
}

// H_shift d / 24 [ c/d - 1/(h_c + d/c) ].
double shifted_well_energy_closed(double hamaker_shift, double diameter, double shift_c,
                                  double cutoff) {
  return hamaker_shift * diameter / 24.0 *
         (shift_c / diameter - 1.0 / (cutoff + diameter / shift_c));
}

long particle_count(const Scene& s) {
  if (s.count_given) return s.count;
  double volume = s.size_d[0] * s.size_d[1] * s.size_d[2];  // in d^3
  return std::lround(s.filling_fraction * volume * 6.0 / M_PI);
}

double neighbour_cells(const Scene& s) {
  const double edge = 1.0 + s.cutoff_d + s.skin_d;
  return std::max(1.0, std::floor(s.size_d[0] / edge)) *
         std::max(1.0, std::floor(s.size_d[1] / edge)) * (std::floor(s.size_d[2] / edge) + 1.0);
}

double memory_estimate_bytes(const Scene& s) {
  constexpr double kBytesPerParticle = 1024, kBytesPerCell = 8, kBase = 64e6;
  return kBase + kBytesPerParticle * double(particle_count(s)) + kBytesPerCell * neighbour_cells(s);
}

Derived derive(const Scene& s) {
  Derived d{};
  d.n_particles = particle_count(s);
  d.diameter = s.diameter;
  d.mass = s.density * M_PI * std::pow(s.diameter, 3) / 6.0;
  for (int k = 0; k < 3; ++k) d.box[k] = s.size_d[k] * s.diameter;
  d.m_eff_pair = 0.5 * d.mass;
  d.m_eff_wall = d.mass;
  d.gamma_pair = restitution_to_damping(s.restitution, s.stiffness, d.m_eff_pair);
  d.gamma_wall = restitution_to_damping(s.restitution, s.stiffness, d.m_eff_wall);
  d.contact_time_pair = contact_time(s.stiffness, d.gamma_pair, d.m_eff_pair);
  d.contact_time_wall = contact_time(s.stiffness, d.gamma_wall, d.m_eff_wall);
  d.cutoff = s.cutoff_d * s.diameter;
  d.reach = s.diameter + d.cutoff;
  d.omega = 2.0 * M_PI * s.frequency;
  d.wall_peak_speed = d.omega * s.amplitude_d * s.diameter;
  d.dt_stability = 2.0 / std::sqrt(s.stiffness / d.m_eff_pair);
  d.dt_limit = d.contact_time_pair / 10.0;
  d.filling_fraction = d.n_particles * M_PI / 6.0 / (s.size_d[0] * s.size_d[1] * s.size_d[2]);

  switch (s.shift_scale_mode) {
    case ShiftScaleMode::number:
      d.shift_scale = s.shift_scale;
      break;
    case ShiftScaleMode::paper_printed:
      d.shift_scale = kPaperPrintedShiftScale;
      break;
    case ShiftScaleMode::energy: {
      // H_shift such that the two laws release the same energy between cutoff and contact.
      double original =
          hamaker_well_energy_quadrature(s.hamaker, s.diameter, s.saturation, d.cutoff);
      double per_unit = shifted_well_energy_quadrature(1.0, s.diameter, s.shift_c, d.cutoff);
      d.shift_scale = s.hamaker > 0 ? original / per_unit / s.hamaker : 0.0;
      break;
    }
  }
  d.hamaker_shift = s.vdw_model == vdw_model_of<VdwShifted>() ? d.shift_scale * s.hamaker : 0.0;

  d.contact = {s.stiffness, d.gamma_pair};
  d.wall = {s.stiffness, d.gamma_wall, 0.5 * s.diameter};
  d.vdw = make_vdw_law(s.vdw_model, {s.hamaker, d.shift_scale * s.hamaker, s.diameter, s.shift_c,
                                     s.saturation, d.cutoff});
  // 0.0 - U(0) rather than -U(0): +0.0 for a law without a well.
  d.well_depth = std::visit([](const auto& law) { return 0.0 - law.eval(0.0).energy; }, d.vdw);
  // A pair arriving at relative speed v gains the well depth W before contact and keeps eps^2
  // of its kinetic energy; it cannot climb back out when eps^2 (m_eff v^2/2 + W) < W.
  double eps = s.restitution;
  d.escape_speed = std::sqrt(2.0 * d.well_depth / d.m_eff_pair);
  d.capture_speed = d.escape_speed * std::sqrt(1.0 - eps * eps) / eps;
  return d;
}

std::vector<std::pair<std::string, double>> Derived::table() const {
  return {{"N", double(n_particles)},
          {"diameter", diameter},
          {"mass", mass},
          {"filling_fraction", filling_fraction},
          {"box_x", box[0]},
          {"box_y", box[1]},
          {"box_z", box[2]},
          {"gamma_pair", gamma_pair},
          {"gamma_wall", gamma_wall},
          {"contact_time_pair", contact_time_pair},
          {"contact_time_wall", contact_time_wall},
          {"hamaker_shift", hamaker_shift},
          {"shift_scale", shift_scale},
          {"cutoff", cutoff},
          {"well_depth", well_depth},
          {"capture_speed", capture_speed},
          {"escape_speed", escape_speed},
          {"omega", omega},
          {"wall_peak_speed", wall_peak_speed},
          {"dt_stability", dt_stability},
          {"dt_limit", dt_limit}};
}

}  // namespace vdwgran
