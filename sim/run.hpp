// A run in a run directory (CONTRACT.md "Run directory"): scene.toml, traj.h5, events.jsonl,
// a progress line on stderr. The driver's `vdwgran run` is this function.
#pragma once
#include <string>

#include "sim/scene.hpp"

namespace vdwgran {

struct RunOptions {
  std::string directory;
  bool progress = true;  // a progress line with rate and ETA on stderr for runs over a few seconds
};

struct RunSummary {
  std::string state_hash;
  long steps = 0;
  long neighbour_builds = 0;
  double wall_seconds = 0;
  double ns_per_particle_step = 0;
};

RunSummary run_in_directory(const Scene& scene, const RunOptions& options);

// Writes `text` to PATH.tmp, flushes it and renames it to PATH.
void write_file_atomic(const std::string& path, const std::string& text);
// Appends one line to PATH (events.jsonl).
void append_line(const std::string& path, const std::string& line);

}  // namespace vdwgran
