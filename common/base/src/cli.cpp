#include "svr/base/cli.h"

#include <CLI/CLI.hpp>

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

}  // namespace svr
