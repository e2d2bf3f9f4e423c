#include "svr/base/logging.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

namespace svr {
namespace {

using ::testing::HasSubstr;

// Clears SVR_LOG_LEVEL for each test and puts back whatever was there.
class LoggingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* value = std::getenv(kLogLevelEnvVar)) {
      saved_env_ = value;
    }
    ::unsetenv(kLogLevelEnvVar);
  }
  void TearDown() override {
    if (saved_env_) {
      ::setenv(kLogLevelEnvVar, saved_env_->c_str(), 1);
    } else {
      ::unsetenv(kLogLevelEnvVar);
    }
  }

  std::optional<std::string> saved_env_;
};

std::string InvalidArgumentOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::invalid_argument";
  return "";
}

TEST(ParseLogLevel, MapsEveryAcceptedName) {
  EXPECT_EQ(ParseLogLevel("trace"), spdlog::level::trace);
  EXPECT_EQ(ParseLogLevel("debug"), spdlog::level::debug);
  EXPECT_EQ(ParseLogLevel("info"), spdlog::level::info);
  EXPECT_EQ(ParseLogLevel("warn"), spdlog::level::warn);
  EXPECT_EQ(ParseLogLevel("error"), spdlog::level::err);
  EXPECT_EQ(ParseLogLevel("critical"), spdlog::level::critical);
  EXPECT_EQ(ParseLogLevel("off"), spdlog::level::off);
  EXPECT_EQ(AcceptedLogLevels().size(), 7u);
}

TEST(ParseLogLevel, UnknownNameIsRejectedListingTheAcceptedOnes) {
  EXPECT_EQ(InvalidArgumentOf([] { ParseLogLevel("loud"); }),
            "invalid log level 'loud'; accepted: trace, debug, info, warn, error, critical, off");
}

TEST(ParseLogLevel, NamesAreLowerCaseOnly) {
  EXPECT_THAT(InvalidArgumentOf([] { ParseLogLevel("INFO"); }),
              HasSubstr("invalid log level 'INFO'"));
  EXPECT_THROW(ParseLogLevel("warning"), std::invalid_argument);
}

TEST_F(LoggingTest, FlagTakesPrecedenceOverEnvironment) {
  ::setenv(kLogLevelEnvVar, "error", 1);
  InitLogging("svr_logging_test", "debug");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::debug);
}

TEST_F(LoggingTest, EnvironmentIsUsedWithoutFlag) {
  ::setenv(kLogLevelEnvVar, "error", 1);
  InitLogging("svr_logging_test");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::err);
}

TEST_F(LoggingTest, EmptyEnvironmentCountsAsUnset) {
  ::setenv(kLogLevelEnvVar, "", 1);
  InitLogging("svr_logging_test");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::info);
}

TEST_F(LoggingTest, DefaultsToInfo) {
  InitLogging("svr_logging_test", "trace");
  InitLogging("svr_logging_test");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::info);
}

TEST_F(LoggingTest, DefaultLoggerIsNamedAfterTheProcess) {
  InitLogging("svr_imu");
  EXPECT_EQ(spdlog::default_logger()->name(), "svr_imu");
}

TEST_F(LoggingTest, LinesCarryLevelAndProcessNameOnStderr) {
  ::testing::internal::CaptureStderr();
  InitLogging("svr_imu");  // after capture starts, so the sink sees no terminal: no colors
  spdlog::warn("rate {} Hz", 200);
  spdlog::debug("hidden at info");
  const std::string output = ::testing::internal::GetCapturedStderr();
  EXPECT_THAT(output, ::testing::MatchesRegex(
                          R"(\[[0-9]{4}-[0-9]{2}-[0-9]{2} [0-9:.]+\] \[warning\] \[svr_imu\] )"
                          R"(rate 200 Hz\s*)"));
}

TEST_F(LoggingTest, InvalidEnvironmentLevelNamesItsSource) {
  ::setenv(kLogLevelEnvVar, "loud", 1);
  EXPECT_THAT(InvalidArgumentOf([] { InitLogging("svr_logging_test"); }),
              HasSubstr("invalid log level 'loud' (from SVR_LOG_LEVEL); accepted: trace,"));
}

TEST_F(LoggingTest, InvalidFlagLevelIsRejected) {
  EXPECT_THAT(InvalidArgumentOf([] { InitLogging("svr_logging_test", "verbose"); }),
              HasSubstr("invalid log level 'verbose' (from the level flag)"));
}

TEST_F(LoggingTest, EmptyProcessNameIsRejected) {
  EXPECT_THAT(InvalidArgumentOf([] { InitLogging(""); }),
              HasSubstr("process name must not be empty"));
}

}  // namespace
}  // namespace svr
