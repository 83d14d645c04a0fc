// Error kinds with their documented exit codes (README, "Exit codes").
#pragma once

#include <stdexcept>
#include <string>

namespace spsph {

enum ExitCode : int {
  exit_ok = 0,
  exit_bad_input = 2,     // unreadable or invalid run file, bad command line
  exit_unstable = 3,      // the run went unstable; the last good frame and checkpoint are kept
  exit_output_error = 4,  // an output file could not be written
  exit_interrupted = 5,   // SIGINT/SIGTERM: a checkpoint and a valid .pvd were written first
};

/// Bad input: the message names the file, the dataset or key, and what was expected.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The run went unstable: the message names the particle, the quantity and the time.
struct InstabilityError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An output file could not be written.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace spsph
