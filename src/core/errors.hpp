// Error kinds with their documented exit codes (README, "Exit codes").
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

namespace spsph {

enum ExitCode : int {
  exit_ok = 0,
  exit_bad_input = 2,     // unreadable or invalid run file, bad command line
  exit_unstable = 3,      // the run went unstable; the last good frame and checkpoint are kept
  exit_output_error = 4,  // an output file could not be written
  exit_interrupted = 5,   // SIGINT/SIGTERM: a checkpoint and a valid .pvd were written first
};

/// What each exit code means (--help, --describe).
struct ExitCodeMeaning {
  ExitCode code;
  std::string_view outcome;
  std::string_view meaning;
};
inline constexpr std::array<ExitCodeMeaning, 5> exit_code_meanings{
    {{exit_ok, "completed", "done"},
     {exit_bad_input, "bad input", "unreadable or invalid run file, or a bad command line"},
     {exit_unstable, "unstable", "the run went unstable (the last good frame and checkpoint are kept)"},
     {exit_output_error, "output error", "an output file could not be written"},
     {exit_interrupted, "interrupted", "SIGINT or SIGTERM (a checkpoint is written)"}}};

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
