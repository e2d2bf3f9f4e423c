// deploy/run_scenario.sh, as a user runs it: the named scenario in closed loop as separate
// processes, a summary, and an exit code that says whether it passed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_domain.h"
#include "test_process.h"

namespace svr::testing {
namespace {

using ::testing::HasSubstr;

const std::string kLauncher = std::string(SVR_SOURCE_DIR) + "/deploy/run_scenario.sh";

std::string RunLauncher(const std::string& arguments, const std::string& out, int* exit_code) {
  const CommandResult result = RunCommand("SVR_BUILD_DIR=" + std::string(SVR_BINARY_DIR) + " " + kLauncher + " " +
                                          arguments + " --out " + out);
  *exit_code = result.exit_code;
  return result.output;
}

TEST(RunScenario, ExpertPassesTheRedLightScenarioAndTheSummarySaysWhy) {
  UsePrivateDomain();
  const std::string out = ::testing::TempDir() + "/run_scenario_red_light";
  int exit_code = -1;
  const std::string output = RunLauncher("--scenario red_light --rtf 2 --colocation passthrough", out, &exit_code);
  EXPECT_EQ(exit_code, 0) << output;
  EXPECT_THAT(output, HasSubstr("| outcome | passed |"));
  EXPECT_THAT(output, HasSubstr("| collisions with virtual agents | 0 |"));
  EXPECT_THAT(output, HasSubstr("min time-to-collision"));
  std::ifstream summary(out + "/summary.yaml");
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("passed: true"));
  EXPECT_THAT(text.str(), HasSubstr("road_exits: 0"));
}

TEST(RunScenario, BlindDriverFailsTheCutInWithExitCode3) {
  UsePrivateDomain();
  int exit_code = -1;
  const std::string output = RunLauncher("--scenario cut_in --driver cruise --rtf 2 --colocation passthrough", ::testing::TempDir() + "/run_cut_in", &exit_code);
  EXPECT_EQ(exit_code, 3) << output;
  EXPECT_THAT(output, HasSubstr("collision with cutter"));
}

TEST(RunScenario, ColocationKeepsTheTwinOnTheRobotInTheIndoorCutIn) {
  UsePrivateDomain();
  int exit_code = -1;
  const std::string output =
      RunLauncher("--scenario agx_cut_in --colocation lis", ::testing::TempDir() + "/run_agx_cut_in_lis", &exit_code);
  EXPECT_EQ(exit_code, 0) << output;
  EXPECT_THAT(output, HasSubstr("| outcome | passed |"));
  EXPECT_THAT(output, HasSubstr("| colocation | lis |"));
  EXPECT_THAT(output, HasSubstr("| final state | tracking |"));
}

TEST(RunScenario, UnknownScenarioIsAClearError) {
  int exit_code = -1;
  const std::string output = RunLauncher("--scenario no_such_scenario", ::testing::TempDir() + "/run_none", &exit_code);
  EXPECT_EQ(exit_code, 1);
  EXPECT_THAT(output, HasSubstr("no scenario file"));
}

TEST(RunScenario, SavingArFramesNeedsAPositiveCount) {
  int exit_code = -1;
  const std::string output = RunLauncher("--scenario cut_in --save-ar 0", ::testing::TempDir() + "/run_none", &exit_code);
  EXPECT_EQ(exit_code, 1);
  EXPECT_THAT(output, HasSubstr("--save-ar needs a positive whole number of AR frames, got '0'"));
}

}  // namespace
}  // namespace svr::testing
