// The kinds of failure a user sees, and the exit status each maps to (CONTRACT.md).
#pragma once
#include <stdexcept>
#include <string>

namespace vdwgran {

// The input is wrong: a scene key, a file, a command-line value. Exit status 2.
// The message names the file, the key, the value and what is allowed.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An output cannot be written where the user asked (a full disk, a read-only directory, no
// permission): exit status 2 like any other input problem, with the file and the reason
// (strerror). Nothing half-written is left under a final name.
struct OutputError : InputError {
  using InputError::InputError;
};

// The simulation became invalid (NaN, runaway overlap, particle outside the box). Exit status 3.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace vdwgran
