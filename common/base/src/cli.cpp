#include "svr/base/cli.h"

#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "svr/base/config.h"
#include "svr/base/logging.h"

namespace svr {

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  app.add_option("-c,--config", options.config_path, "YAML configuration file")
      ->check(CLI::ExistingFile);
  app.add_option(
         "--log-level", options.log_level,
         std::string("Log level; default: $") + kLogLevelEnvVar + ", else " + kDefaultLogLevel)
      ->check(CLI::IsMember(AcceptedLogLevels()));
}

std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

CLI::Option* FiniteIn(CLI::Option* option, double lo, double hi) {
  return option->check(CLI::Validator(
      [lo, hi](const std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "not a number: " + text;
        if (!std::isfinite(value) || value < lo || value > hi) {
          return "must be a finite number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) +
                 "], got " + text;
        }
        return {};
      },
      "FINITE in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]"));
}

int ExitCodeOf(const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& error) {
    spdlog::error("{}", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    spdlog::error("{}", error.what());
    return 2;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}

}  // namespace svr
