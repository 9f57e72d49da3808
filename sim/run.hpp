// A run in a run directory (CONTRACT.md "Run directory"): scene.toml, traj.h5, checkpoint.h5,
// events.jsonl, a progress line on stderr. The driver's `vdwgran run` is this function.
//
// What a run directory holds at every moment, however the process ends (SIGKILL included):
//   checkpoint.h5  the state at the last checkpoint (step 0, every run.checkpoint_every steps,
//                  at SIGINT/SIGTERM, at the end), replaced only by rename;
//   traj.h5        a complete H5MD file with every row up to its /parameters last_step, which
//                  is at or after the checkpoint's step (committed by copy and rename at every
//                  frame and checkpoint); `complete` = 1 once the run has finished;
//   traj.h5.part   the file being appended to (may be unreadable after SIGKILL: never read
//                  except by the run itself, which rebuilds it from traj.h5 on --resume);
//   *.tmp          half-written copies, ignored and overwritten.
// --resume continues from checkpoint.h5 with traj.h5 cut back to the checkpoint's step; the
// final state and trajectory are bit-identical to an uninterrupted run's.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>

#include "sim/files.hpp"
#include "sim/scene.hpp"

namespace vdwgran {

struct RunOptions {
  std::string directory;
  bool progress = true;  // a progress line with rate and ETA on stderr for runs over a few seconds
  bool resume = false;   // continue from DIRECTORY/checkpoint.h5
  // Polled after every step with the step just taken: a signal number stops the run after a
  // checkpoint (RunInterrupted). Empty: the signal caught by install_stop_handlers(), if any.
  std::function<int(long step)> stop_requested;
};

struct RunSummary {
  std::string state_hash;
  long steps = 0;
  long first_step = 0;  // where this invocation started (the checkpoint's step on resume)
  long neighbour_builds = 0;
  double wall_seconds = 0;
  double ns_per_particle_step = 0;
  bool already_complete = false;  // --resume of a finished run: nothing was done
};

// SIGINT or SIGTERM stopped the run; a checkpoint at `step` was written. Exit 128 + signal.
struct RunInterrupted : std::runtime_error {
  RunInterrupted(int signal_number, long at_step, const std::string& what)
      : std::runtime_error(what), signal(signal_number), step(at_step) {}
  int signal;
  long step;
};

RunSummary run_in_directory(const Scene& scene, const RunOptions& options);

// SIGINT and SIGTERM held back (blocked, kept pending) from the first line of main until the
// command knows what to do with them: a stop that comes while a run is still being set up
// then checkpoints it like one that comes later, instead of killing it half-made.
void hold_stop_signals();
// Back to their default action (a command that does not checkpoint: info, analyze, export).
void release_stop_signals();
// SIGINT and SIGTERM set a flag (nothing else: async-signal-safe) that runs poll every step;
// then the held signals are released (one that came meanwhile sets the flag at once).
void install_stop_handlers();

}  // namespace vdwgran
