// The only file of sim/ that talks to HDF5 (through h5/h5.hpp): the trajectory (H5MD 1.1,
// docs/INTERFACE.md "traj.h5") and the checkpoint.
//
// Trajectory files: frames are appended to PATH.part. commit() makes PATH a complete copy of
// what has been appended (copied to PATH.tmp, flushed, renamed), so PATH is at every moment a
// readable H5MD file holding every frame up to its last commit; finish() renames PATH.part to
// PATH. /parameters carries two attributes: last_step (the last step whose rows are in the
// file) and complete (1 once the run has finished).
#pragma once
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sim/checkpoint.hpp"
#include "sim/simulation.hpp"
#include "sim/state.hpp"

namespace vdwgran {

struct TrajectoryHeader {
  std::size_t n_particles;
  double box[3];          // m
  double diameter, mass;  // m, kg: /particles/all/diameter and mass
  std::string scene_toml, scene_hash;
  std::vector<std::pair<std::string, double>> derived;
  std::vector<std::pair<std::string, std::string>> provenance;
  std::string author_name = "unknown", author_email;  // /h5md/author: who ran the program
};

class TrajectoryWriter {
 public:
  // A new trajectory in PATH.part (an old PATH.part is replaced).
  TrajectoryWriter(const std::string& path, const TrajectoryHeader& header);
  // Continues the committed PATH from `step` (resume): PATH is copied to PATH.part and every
  // series is cut back to the rows with step <= `step`. Raises InputError when PATH is missing,
  // unreadable, or was committed before `step`.
  static std::unique_ptr<TrajectoryWriter> resume(const std::string& path, long step);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  // One frame: positions, velocities and the walls' z (bottom, top) at `time`.
  void append_frame(const State& s, double time, double wall_bottom, double wall_top);
  void append_observables(const Thermo& t);
  // Makes PATH a complete, readable copy of everything appended up to `step`.
  void commit(long step);
  // Marks the file complete, closes it and renames PATH.part to PATH.
  void finish(long step);

 private:
  TrajectoryWriter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a trajectory holds, series by series (/particles/all/position, /observables/..):
// the steps, and a hash of the times and values. Two runs wrote the same trajectory when
// their fingerprints are equal.
struct SeriesFingerprint {
  std::vector<long> steps;
  std::string data_hash;
  bool operator==(const SeriesFingerprint& o) const {
    return steps == o.steps && data_hash == o.data_hash;
  }
};
std::map<std::string, SeriesFingerprint> trajectory_fingerprint(const std::string& path);
// /parameters attributes last_step and complete of a trajectory (-1 / false when absent).
std::pair<long, bool> trajectory_progress(const std::string& path);

// checkpoint.h5: written to PATH.tmp, flushed and renamed to PATH.
void write_checkpoint_file(const std::string& path, const Checkpoint& c);
// Raises InputError naming PATH when it is missing, not HDF5, or not a vdwgran checkpoint.
Checkpoint read_checkpoint_file(const std::string& path);

}  // namespace vdwgran
