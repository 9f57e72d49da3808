#include "sim/init.hpp"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <cmath>
#include <memory>
#include <string>

#include "sim/error.hpp"
#include "sim/neighbour.hpp"

namespace vdwgran {
namespace {

using Rng = std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)>;

Rng make_rng(std::uint64_t seed, RngStream stream) {
  Rng r(gsl_rng_alloc(gsl_rng_mt19937), &gsl_rng_free);
  gsl_rng_set(r.get(), stream_seed(seed, stream));
  return r;
}

void place_gas(const Scene& sc, const Derived& dv, State& s, gsl_rng* rng) {
  const double d = dv.diameter, lx = dv.box[0], ly = dv.box[1], lz = dv.box[2];
  const std::size_t n = s.size();
  // A grid of cells of side >= d: an overlap can only be with a particle of a neighbour cell.
  const int gx = std::max(1, int(lx / d)), gy = std::max(1, int(ly / d)),
            gz = std::max(1, int(lz / d));
  std::vector<std::vector<std::uint32_t>> grid(std::size_t(gx) * gy * gz);
  auto cell = [&](double x, double y, double z, int& cx, int& cy, int& cz) {
    cx = std::min(gx - 1, int(x / lx * gx));
    cy = std::min(gy - 1, int(y / ly * gy));
    cz = std::min(gz - 1, int(z / lz * gz));
  };
  const long max_attempts = 2000 * long(n) + 100000;
  long attempts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (;;) {
      if (++attempts > max_attempts)
        throw InputError(
            "scene " + sc.source +
            ": particles.filling_fraction = " + std::to_string(dv.filling_fraction) +
            " (N = " + std::to_string(n) + ") is too high to place a random gas: placed " +
            std::to_string(i) + " particles in " + std::to_string(max_attempts) +
            " attempts; random sequential addition jams near 0.38 of the space the centres can "
            "reach, "
            "so use a lower filling fraction (< 0.3 is safe) or init.mode = \"explicit\"");
      double x = gsl_rng_uniform(rng) * lx;
      double y = gsl_rng_uniform(rng) * ly;
      double z = 0.5 * d + gsl_rng_uniform(rng) * (lz - d);
      int cx, cy, cz;
      cell(x, y, z, cx, cy, cz);
      bool free = true;
      for (int a = -1; a <= 1 && free; ++a)
        for (int b = -1; b <= 1 && free; ++b)
          for (int c = -1; c <= 1 && free; ++c) {
            int zz = cz + a;
            if (zz < 0 || zz >= gz) continue;
            int yy = (cy + b + gy) % gy, xx = (cx + c + gx) % gx;
            for (std::uint32_t j : grid[(std::size_t(zz) * gy + yy) * gx + xx]) {
              double dx = PeriodicBox::wrap_delta(s.x[j] - x, lx);
              double dy = PeriodicBox::wrap_delta(s.y[j] - y, ly);
              double dz = s.z[j] - z;
              if (dx * dx + dy * dy + dz * dz < d * d) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      s.x[i] = x, s.y[i] = y, s.z[i] = z;
      grid[(std::size_t(cz) * gy + cy) * gx + cx].push_back(std::uint32_t(i));
      break;
    }
  }
}

void gas_velocities(const Scene& sc, const Derived& dv, State& s, gsl_rng* rng) {
  const std::size_t n = s.size();
  double speed = sc.init_speed > 0 ? sc.init_speed : dv.wall_peak_speed;
  for (std::size_t i = 0; i < n; ++i) {
    s.vx[i] = gsl_ran_gaussian(rng, 1.0);
    s.vy[i] = gsl_ran_gaussian(rng, 1.0);
    s.vz[i] = gsl_ran_gaussian(rng, 1.0);
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += s.vx[i], my += s.vy[i];
  mx /= double(n), my /= double(n);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s.vx[i] -= mx, s.vy[i] -= my;
    sum2 += s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i];
  }
  double scale = sum2 > 0 ? speed / std::sqrt(sum2 / double(n)) : 0.0;
  for (std::size_t i = 0; i < n; ++i) s.vx[i] *= scale, s.vy[i] *= scale, s.vz[i] *= scale;
}

}  // namespace

unsigned long stream_seed(std::uint64_t seed, RngStream stream) {
  // splitmix64 of seed and stream; MT19937 takes a 32-bit seed (0 is mapped by GSL to 4357).
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ULL + std::uint64_t(stream) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<unsigned long>(z & 0xffffffffULL);
}

State initial_state(const Scene& sc, const Derived& dv) {
  State s;
  s.resize(std::size_t(dv.n_particles));
  if (sc.init_mode == InitMode::explicit_state) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      s.x[i] = sc.positions_d[i][0] * dv.diameter;
      s.y[i] = sc.positions_d[i][1] * dv.diameter;
      s.z[i] = sc.positions_d[i][2] * dv.diameter;
      if (!sc.velocities.empty()) {
        s.vx[i] = sc.velocities[i][0];
        s.vy[i] = sc.velocities[i][1];
        s.vz[i] = sc.velocities[i][2];
      }
    }
    return s;
  }
  Rng positions = make_rng(sc.seed, RngStream::gas_positions);
  place_gas(sc, dv, s, positions.get());
  Rng velocities = make_rng(sc.seed, RngStream::gas_velocities);
  gas_velocities(sc, dv, s, velocities.get());
  return s;
}

}  // namespace vdwgran
