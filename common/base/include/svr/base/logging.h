#pragma once

// Process-wide logging setup for SVR executables. Libraries do not call this and do not
// log: they return or throw, and the executable's code logs through spdlog.

#include <spdlog/common.h>

#include <string>
#include <vector>

namespace svr {

/// Environment variable consulted when no level flag is given.
inline constexpr const char* kLogLevelEnvVar = "SVR_LOG_LEVEL";

/// Level used when neither the flag nor the environment sets one.
inline constexpr const char* kDefaultLogLevel = "info";

/// The accepted level names, from most to least verbose:
/// trace, debug, info, warn, error, critical, off.
const std::vector<std::string>& AcceptedLogLevels();

/// The spdlog level called `name` (exactly one of AcceptedLogLevels(), lower case).
/// @throws std::invalid_argument naming `name` and the accepted levels.
spdlog::level::level_enum ParseLogLevel(const std::string& name);

/// Makes a stderr logger named `process_name` the spdlog default logger. Its lines carry
/// the time, the level and the process name. The level comes from `level_flag` if it is
/// not empty, else from $SVR_LOG_LEVEL if set and not empty, else "info".
/// Call it once at the start of main(); calling it again replaces the default logger.
/// @throws std::invalid_argument if `process_name` is empty, or if the chosen level is not
///   accepted (the message says whether it came from the flag or the environment).
void InitLogging(const std::string& process_name, const std::string& level_flag = "");

}  // namespace svr
