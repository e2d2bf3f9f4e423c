#include "svr/base/cli.h"

#include "svr/base/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace svr {
namespace {

using ::testing::HasSubstr;

// Parses `args` (without the program name) into a fresh app with the common options.
void Parse(CommonOptions& options, std::vector<const char*> args) {
  CLI::App app("test");
  AddCommonOptions(app, options);
  args.insert(args.begin(), "svr_test");
  app.parse(static_cast<int>(args.size()), args.data());
}

class CommonOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_path_ = (std::filesystem::temp_directory_path() /
                    ("svr_cli_test_" + std::to_string(::getpid()) + ".yaml"))
                       .string();
    std::ofstream(config_path_) << "a: 1\n";
  }
  void TearDown() override { std::filesystem::remove(config_path_); }

  std::string config_path_;
};

TEST_F(CommonOptionsTest, ParsesConfigAndLogLevel) {
  CommonOptions options;
  Parse(options, {"--config", config_path_.c_str(), "--log-level", "debug"});
  EXPECT_EQ(options.config_path, config_path_);
  EXPECT_EQ(options.log_level, "debug");
}

TEST_F(CommonOptionsTest, ShortConfigFlagWorks) {
  CommonOptions options;
  Parse(options, {"-c", config_path_.c_str()});
  EXPECT_EQ(options.config_path, config_path_);
}

TEST_F(CommonOptionsTest, OptionsStayEmptyWhenNotGiven) {
  CommonOptions options;
  Parse(options, {});
  EXPECT_TRUE(options.config_path.empty());
  EXPECT_TRUE(options.log_level.empty());
}

TEST_F(CommonOptionsTest, MissingConfigFileIsRejected) {
  CommonOptions options;
  try {
    Parse(options, {"--config", "/nonexistent/svr.yaml"});
    FAIL() << "expected CLI::ValidationError";
  } catch (const CLI::ValidationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/svr.yaml"));
    EXPECT_THAT(e.what(), HasSubstr("does not exist"));
  }
}

TEST_F(CommonOptionsTest, UnknownLogLevelIsRejected) {
  CommonOptions options;
  try {
    Parse(options, {"--log-level", "loud"});
    FAIL() << "expected CLI::ValidationError";
  } catch (const CLI::ValidationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--log-level"));
    EXPECT_THAT(e.what(), HasSubstr("loud"));
  }
}

TEST(ExitCodeOf, BadInputIsTwoOtherErrorsOneOtherwiseTheBodysCode) {
  EXPECT_EQ(ExitCodeOf([] { return 0; }), 0);
  EXPECT_EQ(ExitCodeOf([] { return 3; }), 3);
  EXPECT_EQ(ExitCodeOf([]() -> int { throw std::invalid_argument("bad option"); }), 2);
  EXPECT_EQ(ExitCodeOf([]() -> int { throw ConfigError("file.yaml: bad key"); }), 2);
  EXPECT_EQ(ExitCodeOf([]() -> int { throw std::runtime_error("disk full"); }), 1);
}

}  // namespace
}  // namespace svr
