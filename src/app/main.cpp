// spsph-solver: the solver's command-line entry.
#include <atomic>
#include <csignal>
#include <exception>
#include <iostream>

#include "app/cli.hpp"
#include "core/errors.hpp"

namespace {
// The one process-wide flag: a signal handler can only reach a static object.
std::atomic<int> stop_signal{0};
extern "C" void request_stop(int signal_number) { stop_signal.store(signal_number); }
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  try {
    const auto command_line = spsph::parse_command_line(std::vector<std::string>(argv + 1, argv + argc));
    return spsph::run_solver(command_line, &stop_signal);
  } catch (const spsph::InputError& e) {
    std::cerr << "spsph-solver: error: " << e.what() << "\n";
    return spsph::exit_bad_input;
  } catch (const spsph::OutputError& e) {
    std::cerr << "spsph-solver: output error: " << e.what() << "\n";
    return spsph::exit_output_error;
  } catch (const spsph::InstabilityError& e) {
    std::cerr << "spsph-solver: unstable: " << e.what() << "\n";
    return spsph::exit_unstable;
  } catch (const std::exception& e) {
    std::cerr << "spsph-solver: error: " << e.what() << "\n";
    return spsph::exit_output_error;
  }
}
