// ColocationNodeConfig::FromConfig: the node section of a good file read into the struct, the
// defaults of an empty one (and the shipped file), what each method implies for the filter,
// a relative scenario resolved against the file; unknown keys, out-of-range and unknown
// values and what ColocationConfig::Validate refuses, rejected with file, key and line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "svr/base/config.h"
#include "svr/colocation/colocation_node_config.h"

namespace svr::colocation {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

ColocationNodeConfig FromYaml(const std::string& yaml, const std::string& origin = "colocation.yaml") {
  return ColocationNodeConfig::FromConfig(ConfigNode::FromString(yaml, origin));
}

TEST(ColocationNodeConfigFromConfig, ReadsTheNodeSectionOfAGoodFile) {
  const ColocationNodeConfig config = FromYaml(R"(
node:
  method: lio
  publish_at_imu_rate: false
  initial_pose: config
  scenario: /scenarios/cut_in.yaml
colocation:
  points: {blind_radius_m: 0.3}
)");
  EXPECT_EQ(config.method, "lio");
  EXPECT_FALSE(config.publish_at_imu_rate);
  EXPECT_FALSE(config.initial_pose_from_scenario);
  EXPECT_EQ(config.scenario_path, "/scenarios/cut_in.yaml");
  EXPECT_DOUBLE_EQ(config.colocation.blind_radius_m, 0.3);
}

TEST(ColocationNodeConfigFromConfig, AnEmptyFileGivesTheDefaults) {
  const ColocationNodeConfig config = FromYaml("{}");
  const ColocationNodeConfig code;
  EXPECT_EQ(config.method, code.method);
  EXPECT_EQ(config.publish_at_imu_rate, code.publish_at_imu_rate);
  EXPECT_EQ(config.initial_pose_from_scenario, code.initial_pose_from_scenario);
  EXPECT_EQ(config.scenario_path, "");  // no node section: nothing asks for the scenario
  EXPECT_TRUE(config.colocation.drift_term);
  EXPECT_FALSE(config.colocation.map_alignment.enabled());
}

TEST(ColocationNodeConfigFromConfig, TheShippedFileRunsLisFromTheCutInScenario) {
  const ColocationNodeConfig shipped =
      ColocationNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/colocation.yaml");
  EXPECT_EQ(shipped.method, "lis");
  EXPECT_TRUE(shipped.publish_at_imu_rate);
  EXPECT_TRUE(shipped.initial_pose_from_scenario);
  EXPECT_EQ(shipped.scenario_path, std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/cut_in.yaml");
  EXPECT_TRUE(shipped.colocation.drift_term);
}

TEST(ColocationNodeConfigFromConfig, TheMethodSetsTheDriftTermAndTheMapAlignment) {
  const ColocationNodeConfig lis = FromYaml("node: {method: lis, initial_pose: config}\n");
  EXPECT_TRUE(lis.colocation.drift_term);
  EXPECT_EQ(lis.colocation.map_alignment.method, "none");
  const ColocationNodeConfig lio = FromYaml("node: {method: lio, initial_pose: config}\n");
  EXPECT_FALSE(lio.colocation.drift_term);
  EXPECT_EQ(lio.colocation.map_alignment.method, "none");
  const ColocationNodeConfig gicp = FromYaml("node: {method: lio_gicp, initial_pose: config}\n");
  EXPECT_FALSE(gicp.colocation.drift_term);
  EXPECT_EQ(gicp.colocation.map_alignment.method, "gicp");
}

TEST(ColocationNodeConfigFromConfig, ResolvesARelativeScenarioAgainstTheFilesFolder) {
  EXPECT_EQ(FromYaml("node: {scenario: ../scenarios/a.yaml}\n", "/etc/svr/config/colocation.yaml").scenario_path,
            "/etc/svr/scenarios/a.yaml");
  EXPECT_EQ(FromYaml("node: {scenario: /abs/a.yaml}\n", "/etc/svr/config/colocation.yaml").scenario_path,
            "/abs/a.yaml");
}

TEST(ColocationNodeConfigFromConfig, RejectsAnUnknownKeyNamingFileKeyLineAndTheNearMiss) {
  EXPECT_THAT([] { FromYaml("node:\n  initial_pose: config\n  metod: lio\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("colocation.yaml: unknown key 'node.metod' (line 3)")));
  EXPECT_THAT([] { FromYaml("node:\n  initial_pose: config\n  metod: lio\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("did you mean 'method'?")));
  EXPECT_THAT([] { FromYaml("colocaton: {}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown key 'colocaton' (line 1)")));
}

TEST(ColocationNodeConfigFromConfig, RejectsAnOutOfRangeValueWithTheRangeAndTheValue) {
  EXPECT_THAT([] { FromYaml("colocation:\n  points:\n    blind_radius_m: 11\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "colocation.yaml: key 'colocation.points.blind_radius_m' (line 3): expected a value in [0, 10], "
                  "got 11")));
}

TEST(ColocationNodeConfigFromConfig, RejectsUnknownMethodsAndInitialPosesSayingWhatIsAllowed) {
  EXPECT_THAT([] { FromYaml("node:\n  method: icp\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "colocation.yaml: key 'node.method' (line 2): 'icp' is not a method: use lis, lio or lio_gicp")));
  EXPECT_THAT([] { FromYaml("node:\n  initial_pose: gps\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("key 'node.initial_pose' (line 2): 'gps': use scenario or config")));
}

TEST(ColocationNodeConfigFromConfig, AnInitialPoseFromTheScenarioNeedsTheScenarioFile) {
  EXPECT_THAT([] { FromYaml("node:\n  method: lis\n"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("colocation.yaml: "),
                                               HasSubstr("initial_pose: scenario needs the scenario file"))));
}

TEST(ColocationNodeConfigFromConfig, ReportsWhatValidateRefusesWithTheFile) {
  // Each value within its own range, but the range must exceed the blind radius.
  EXPECT_THAT([] { FromYaml("colocation:\n  points: {blind_radius_m: 5, max_range_m: 2}\n"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("colocation.yaml: "),
                                               HasSubstr("colocation config: max_range_m must exceed blind_radius_m"))));
}

}  // namespace
}  // namespace svr::colocation
