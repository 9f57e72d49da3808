// Everything a run needs to continue bit for bit (CONTRACT.md "checkpoint.h5"), as plain data.
// The file format lives in sim/hdf5_io.cpp; this file decides what is in it.
//
// What the next step reads, and so what a checkpoint holds:
//   - the State: step, id (storage is permuted along space at neighbour rebuilds, so the
//     arrays are kept in storage order with their ids), x, y, z, vx, vy, vz, and the forces
//     fx, fy, fz of the last evaluation (the next first half kick uses them), the per-particle
//     wall-contact states and the Books (wall work, dissipation, the powers of the last
//     evaluation for the trapezoid rule, collision counts);
//   - the neighbour list: its reference positions (the list, and thus the summation order, is
//     a function of them), the per-entry contact states (collision counts: separated, touching,
//     near; see ContactState) and the build count;
//   - E(0), for the energy-balance residual.
// There is no random-number state: the RNG is only drawn at initialisation (gas placement and
// velocities, seeded from run.seed); after step 0 the dynamics are deterministic.
// Doubles are stored as raw IEEE doubles, so a restore gives the same bits.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene.hpp"
#include "sim/simulation.hpp"
#include "sim/state.hpp"

namespace vdwgran {

inline constexpr int kCheckpointFormat = 1;

struct Checkpoint {
  int format = kCheckpointFormat;
  std::string scene_toml;       // the resolved scene (for people)
  std::string scene_canonical;  // Scene::canonical_json(), compared on resume
  std::string scene_hash;
  std::string writer;  // vdwgran version and commit
  State state;
  std::vector<double> reference_x, reference_y, reference_z;
  std::vector<std::uint8_t> touching;  // the neighbour list's contact states, per entry
  long list_builds = 0;
  double initial_energy = 0;
  std::string content_hash;  // FNV-1a of every field above but the texts: detects a damaged file

  long step() const { return state.step; }
};

// The checkpoint of the simulation as it stands (between two steps).
Checkpoint capture(const Simulation& sim, const Scene& scene);
// The fingerprint of the numbers of a checkpoint (stored in the file, checked on reading).
std::string checkpoint_content_hash(const Checkpoint& c);
// Raises InputError naming FILE when the checkpoint is not self-consistent (sizes, ids, hash).
void validate_checkpoint(const Checkpoint& c, const std::string& file);
// Raises InputError when `scene` is not the scene of the checkpoint, naming each key that
// differs with both values.
void require_same_scene(const Checkpoint& c, const Scene& scene, const std::string& file);
// The simulation continued from a checkpoint (of the same scene).
Simulation restore(const Checkpoint& c, const Scene& scene, const std::string& file);

// "drive.amplitude_d: 0.46 -> 0.5; run.steps: 1000 -> 2000" between two canonical scenes;
// empty when they agree.
std::vector<std::string> scene_differences(const std::string& canonical_a,
                                           const std::string& canonical_b);

}  // namespace vdwgran
