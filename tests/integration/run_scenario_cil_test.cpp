// deploy/run_scenario.sh --driver cil: the learned policy (here a seeded small random network
// saved by the test: plumbing, not driving) closes the loop over DDS on the real camera; the
// gateway, started in drive mode auto_policy, accepts its POLICY commands.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include <torch/torch.h>

#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "test_domain.h"
#include "test_process.h"

namespace svr::testing {
namespace {

using ::testing::HasSubstr;

const std::string kLauncher = std::string(SVR_SOURCE_DIR) + "/deploy/run_scenario.sh";

std::string SaveSmallModel(const std::string& dir) {
  std::filesystem::create_directories(dir);
  torch::manual_seed(13);
  cil::NetworkConfig config;
  config.width_multiplier = 0.0625;
  cil::CilNetwork network(config);
  const std::string path = dir + "/policy.pt";
  cil::SaveModel(network, path);
  return path;
}

CommandResult RunLauncher(const std::string& arguments) {
  return RunCommand("SVR_BUILD_DIR=" + std::string(SVR_BINARY_DIR) + " " + kLauncher + " " + arguments);
}

TEST(RunScenarioCil, ThePoliciesCommandsReachTheGatewayAndAreAccepted) {
  UsePrivateDomain();
  const std::string out = ::testing::TempDir() + "/run_scenario_cil_" + std::to_string(::getpid());
  const std::string model = SaveSmallModel(out + "/model");
  const CommandResult result = RunLauncher("--scenario red_light --driver cil --model " + model +
                                           " --cil-camera real --colocation passthrough --rtf 2 --out " + out);
  // A random network fails or passes the scenario (3 or 0); anything else is an error.
  EXPECT_TRUE(result.exit_code == 0 || result.exit_code == 3) << result.output;
  std::smatch gateway;
  ASSERT_TRUE(std::regex_search(result.output, gateway,
                                std::regex("stopped: ([0-9]+) drive commands received, ([0-9]+) rejected")))
      << result.output;
  const long received = std::stol(gateway[1]);
  const long rejected = std::stol(gateway[2]);
  // 15 Hz images over the 20 s scenario: about 300 commands; none refused by the arbiter.
  EXPECT_GT(received, 100) << result.output;
  EXPECT_EQ(rejected, 0) << result.output;
  std::smatch images;
  ASSERT_TRUE(std::regex_search(result.output, images, std::regex("stopped: camera images ([0-9]+) accepted")))
      << result.output;
  EXPECT_GT(std::stol(images[1]), 100);
  EXPECT_THAT(result.output, HasSubstr("dropped 0 wrong encoding, 0 malformed, 0 wrong size"));
}

TEST(RunScenarioCil, TheCilDriverNeedsAModelFile) {
  const CommandResult without = RunLauncher("--scenario red_light --driver cil --out " + ::testing::TempDir() + "/run_none");
  EXPECT_EQ(without.exit_code, 1);
  EXPECT_THAT(without.output, HasSubstr("--driver cil needs --model FILE"));
  const CommandResult missing =
      RunLauncher("--scenario red_light --driver cil --model /no/such/policy.pt --out " + ::testing::TempDir() + "/run_none");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("no model file /no/such/policy.pt"));
}

}  // namespace
}  // namespace svr::testing
