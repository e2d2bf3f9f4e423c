#include "svr/base/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace svr {

namespace {

// [2024-05-01 12:00:00.123] [info] [svr_imu] message
constexpr const char* kLogPattern = "[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] [%n] %v";

spdlog::level::level_enum ParseLogLevelFrom(const std::string& name, const std::string& source) {
  static const spdlog::level::level_enum kLevels[] = {
      spdlog::level::trace, spdlog::level::debug,    spdlog::level::info, spdlog::level::warn,
      spdlog::level::err,   spdlog::level::critical, spdlog::level::off};
  const std::vector<std::string>& names = AcceptedLogLevels();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      return kLevels[i];
    }
  }
  std::string accepted;
  for (const std::string& level : names) {
    accepted += (accepted.empty() ? "" : ", ") + level;
  }
  throw std::invalid_argument("invalid log level '" + name + "'" + source +
                              "; accepted: " + accepted);
}

}  // namespace

const std::vector<std::string>& AcceptedLogLevels() {
  static const std::vector<std::string> kNames = {"trace", "debug",    "info", "warn",
                                                  "error", "critical", "off"};
  return kNames;
}

spdlog::level::level_enum ParseLogLevel(const std::string& name) {
  return ParseLogLevelFrom(name, "");
}

void InitLogging(const std::string& process_name, const std::string& level_flag) {
  if (process_name.empty()) {
    throw std::invalid_argument("InitLogging: process name must not be empty");
  }
  spdlog::level::level_enum level;
  if (!level_flag.empty()) {
    level = ParseLogLevelFrom(level_flag, " (from the level flag)");
  } else if (const char* env = std::getenv(kLogLevelEnvVar); env != nullptr && *env != '\0') {
    level = ParseLogLevelFrom(env, std::string(" (from ") + kLogLevelEnvVar + ")");
  } else {
    level = ParseLogLevel(kDefaultLogLevel);
  }
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(process_name, std::move(sink));
  logger->set_pattern(kLogPattern);
  logger->set_level(level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

}  // namespace svr
