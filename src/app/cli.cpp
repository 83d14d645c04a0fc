#include "app/cli.hpp"

#include <charconv>
#include <iostream>
#include <sstream>
#include <type_traits>

#include "app/dispatch.hpp"
#include "core/errors.hpp"
#include "core/version.hpp"
#include "io/run_file.hpp"
#include "kernels/kernels.hpp"
#include "methods/registry.hpp"

namespace spsph {

namespace {

std::string option_name(std::string_view parameter) {
  std::string name(parameter);
  for (char& c : name) {
    if (c == '_') c = '-';
  }
  return name;
}

/// The whole of `text` as a T (double or int); anything else is an InputError naming the option.
template <class T>
T parse_number(const std::string& option, const std::string& text) {
  T value{};
  const auto* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) {
    throw InputError("option --" + option + ": expected " + (std::is_integral_v<T> ? "an integer" : "a number") +
                     ", got '" + text + "'");
  }
  return value;
}

}  // namespace

CommandLine parse_command_line(const std::vector<std::string>& arguments) {
  CommandLine cl;
  RunConfig reference;
  std::vector<std::string> parameter_options;
  for_each_parameter(reference, [&](std::string_view name, auto&, std::string_view) {
    parameter_options.push_back(option_name(name));
  });
  auto value_of = [&](std::size_t& k, const std::string& option) -> std::string {
    if (k + 1 >= arguments.size()) throw InputError("option " + option + " needs a value");
    return arguments[++k];
  };
  for (std::size_t k = 0; k < arguments.size(); ++k) {
    const std::string& arg = arguments[k];
    if (arg == "--help" || arg == "-h") {
      cl.help = true;
    } else if (arg == "--version") {
      cl.version = true;
    } else if (arg == "--list-methods") {
      cl.list_methods = true;
    } else if (arg == "--restart") {
      cl.restart = true;
    } else if (arg == "--quiet") {
      cl.quiet = true;
    } else if (arg == "--output") {
      cl.output_directory = value_of(k, arg);
    } else if (arg == "--gamma") {
      cl.gamma = parse_number<double>("gamma", value_of(k, arg));
    } else if (arg.rfind("--", 0) == 0) {
      const std::string name = arg.substr(2);
      bool known = false;
      for (const auto& option : parameter_options) known = known || option == name;
      if (!known) throw InputError("unknown option " + arg + " (see --help)");
      std::string parameter = name;
      for (char& c : parameter) {
        if (c == '-') c = '_';
      }
      cl.overrides[parameter] = value_of(k, arg);
    } else if (cl.run_file.empty()) {
      cl.run_file = arg;
    } else {
      throw InputError("unexpected argument '" + arg + "': only one run file may be given");
    }
  }
  if (!cl.help && !cl.version && !cl.list_methods && cl.run_file.empty()) {
    throw InputError("missing argument: the run file (HDF5); see --help");
  }
  return cl;
}

void apply_overrides(RunConfig& config, const std::map<std::string, std::string>& overrides) {
  for_each_parameter(config, [&](std::string_view name, auto& value, std::string_view) {
    const auto it = overrides.find(std::string(name));
    if (it == overrides.end()) return;
    using T = std::decay_t<decltype(value)>;
    const std::string option = option_name(name);
    if constexpr (std::is_same_v<T, std::string>) {
      value = it->second;
    } else if constexpr (std::is_same_v<T, int>) {
      value = parse_number<int>(option, it->second);
    } else {
      value = parse_number<double>(option, it->second);
    }
  });
}

std::string help_text() {
  std::ostringstream out;
  out << "usage: spsph-solver [options] RUN_FILE\n\n"
      << "Runs an SPH simulation from an HDF5 run file (SWIFT/Gadget layout, see README) and writes\n"
      << "particles.pvd, particles_*.vtu, diagnostics.csv, checkpoint_*.h5 and run.json to the output "
         "folder.\n\n"
      << "options:\n"
      << "  --output DIR            output folder (default spsph_output)\n"
      << "  --restart               RUN_FILE is a checkpoint: continue it (appends to DIR)\n"
      << "  --gamma G               ideal-gas gamma for files without /Materials (default 5/3)\n"
      << "  --quiet                 no progress line\n"
      << "  --list-methods          print the registered methods, one per line\n"
      << "  --version, --help\n\n"
      << "parameters (override /Parameters of the run file):\n";
  RunConfig defaults;
  for_each_parameter(defaults, [&](std::string_view name, auto& value, std::string_view help) {
    std::ostringstream def;
    def << value;
    std::string left = "  --" + option_name(name) + " V";
    left.resize(26, ' ');
    out << left << help << " [default " << def.str() << "]\n";
  });
  out << "\nmethods: " << registry_names<AllMethods>() << "\nkernels: " << registry_names<AllKernels>()
      << "\n"
      << "\nexit codes: 0 done; 2 bad input; 3 unstable (last good frame and checkpoint kept);\n"
      << "            4 output could not be written; 5 interrupted by SIGINT/SIGTERM (checkpoint written)\n";
  return out.str();
}

int run_solver(const CommandLine& command_line, const std::atomic<int>* stop_signal) {
  if (command_line.help) {
    std::cout << help_text();
    return exit_ok;
  }
  if (command_line.version) {
    std::cout << code_version << "\n";
    return exit_ok;
  }
  if (command_line.list_methods) {
    std::cout << registry_names<AllMethods>("\n") << "\n";
    return exit_ok;
  }
  const int dimension = io::read_dimension(command_line.run_file);
  switch (dimension) {
    case 1:
      return run_dimension<1>(command_line, stop_signal);
    case 2:
      return run_dimension<2>(command_line, stop_signal);
    case 3:
      return run_dimension<3>(command_line, stop_signal);
    default:
      throw InputError(command_line.run_file + ": /Header Dimension must be 1, 2 or 3");
  }
}

}  // namespace spsph
