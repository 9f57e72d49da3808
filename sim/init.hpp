// The initial state (PHYSICS.md "Initial state"): a seeded homogeneous gas, or explicit.
#pragma once
#include <cstdint>

#include "sim/params.hpp"
#include "sim/scene.hpp"
#include "sim/state.hpp"

namespace vdwgran {

// Named random streams: each is GSL's MT19937 (gsl_rng_mt19937, Matsumoto & Nishimura 1998,
// a fixed algorithm on every platform) seeded with splitmix64(seed, stream).
enum class RngStream : std::uint64_t { gas_positions = 1, gas_velocities = 2 };
unsigned long stream_seed(std::uint64_t seed, RngStream stream);

// Gas: N centres drawn uniformly (at least d/2 from the walls at t = 0, at least d apart, by
// random sequential addition), Gaussian velocities rescaled to the r.m.s. speed
// init.speed (0: the wall's peak speed 2 pi nu A) with zero total momentum in x and y.
// Explicit: init.positions_d and init.velocities.
State initial_state(const Scene& scene, const Derived& derived);

}  // namespace vdwgran
