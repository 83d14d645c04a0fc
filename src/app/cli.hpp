// The solver's command line: parsing, parameter overrides, and the run itself.
#pragma once

#include <atomic>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace spsph {

struct CommandLine {
  std::string run_file;
  std::string output_directory = "spsph_output";
  bool restart = false;
  bool help = false;
  bool version = false;
  bool list_methods = false;
  bool describe = false;  // print the solver's description (JSON) and exit
  bool quiet = false;
  std::optional<double> gamma;                   // ideal-gas gamma for files without /Materials
  std::map<std::string, std::string> overrides;  // parameter name -> value text
};

/// Parses argv; throws InputError naming the option and what was expected.
CommandLine parse_command_line(const std::vector<std::string>& arguments);

/// Applies --<parameter> values to the configuration; throws InputError on unparsable values.
void apply_overrides(RunConfig& config, const std::map<std::string, std::string>& overrides);

/// Checks every parameter's range (after the run file and the overrides); throws InputError naming the run
/// file, the parameter and what was expected. `fresh_run`: not a checkpoint, so end_time must follow `time`.
void check_parameters(const RunConfig& config, const std::string& run_file, bool fresh_run, double time);

/// What a range accepts, as the checks and --help say it: "> 0", "in (0, 1]", "0 or 1" (integers),
/// with the range's note in parentheses.
std::string range_text(const Range& range, bool integer);

/// Creates the output folder (and its parents); throws OutputError naming it when that fails.
void create_output_directory(const std::string& directory);

std::string help_text();

/// Reads the run file, runs it and returns the exit code (README "Exit codes").
int run_solver(const CommandLine& command_line, const std::atomic<int>* stop_signal);

template <int Dim>
int run_dimension(const CommandLine& command_line, const std::atomic<int>* stop_signal);

}  // namespace spsph
