#pragma once

// Command-line options every SVR executable shares. CLI11 stays out of the other headers.

#include <functional>
#include <optional>
#include <string>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace svr {

/// Values of the common options; empty when the option was not given.
struct CommonOptions {
  std::string config_path;  // --config / -c: YAML configuration file
  std::string log_level;    // --log-level: for InitLogging(); empty defers to $SVR_LOG_LEVEL
};

/// Adds `--config,-c FILE` (must be an existing file) and `--log-level LEVEL` (one of
/// AcceptedLogLevels()) to `app`, storing into `options`, which must outlive parsing.
/// Neither is required; make --config required with app.get_option("--config")->required().
void AddCommonOptions(CLI::App& app, CommonOptions& options);

/// Parses the command line into @p app. nullopt: go on; otherwise the program's exit code: 0
/// after --help, 2 for every usage error (CLI11's own codes, 105-109, would make a unit with
/// RestartPreventExitStatus=2 restart forever on a missing config file).
std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv);

/// Makes @p option accept only a finite number in [@p lo, @p hi] (CLI::Range lets NaN through,
/// and a pose of 1e30 reaches the ray tracer); returns it for chaining.
CLI::Option* FiniteIn(CLI::Option* option, double lo, double hi);

/// Runs a program's body and turns what it throws into the exit codes every SVR executable
/// uses, logging the message: 2 for bad input (svr::ConfigError, std::invalid_argument: a
/// broken config file, a bad option), 1 for any other error; otherwise what @p body returns.
int ExitCodeOf(const std::function<int()>& body);

}  // namespace svr
