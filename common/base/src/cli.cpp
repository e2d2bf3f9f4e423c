#include "svr/base/cli.h"

#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <stdexcept>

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
