// Fuzz target: the solver's command line and parameter table (parse_command_line, apply_overrides,
// check_parameters). The input is the argument list, one argument per line. An InputError is the expected
// answer to a bad command line; anything else (a crash, a sanitizer report, another exception) is a bug.
#include <cstdint>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "core/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  std::vector<std::string> arguments(1);
  for (std::size_t k = 0; k < size; ++k) {
    if (bytes[k] == '\n') {
      arguments.emplace_back();
    } else {
      arguments.back().push_back(static_cast<char>(bytes[k]));
    }
  }
  try {
    const spsph::CommandLine command_line = spsph::parse_command_line(arguments);
    spsph::RunConfig config;
    spsph::apply_overrides(config, command_line.overrides);
    spsph::check_parameters(config, command_line.run_file, !command_line.restart, 0.0);
  } catch (const spsph::InputError&) {
    // a bad command line, reported as the solver reports it
  }
  return 0;
}
