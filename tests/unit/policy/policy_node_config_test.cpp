// PolicyNodeConfig::FromConfig: every key of a good file read into the struct, the defaults
// of a minimal one (and the shipped file's values), a relative scenario resolved against the
// file; unknown keys, out-of-range values, unknown drivers and refused teleop mappings rejected
// with file, key and line; the timer periods.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "svr/base/config.h"
#include "svr/policy/policy_node_config.h"

namespace svr::policy {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

PolicyNodeConfig FromYaml(const std::string& yaml, const std::string& origin = "policy.yaml") {
  return PolicyNodeConfig::FromConfig(ConfigNode::FromString(yaml, origin));
}

TEST(PolicyNodeConfigFromConfig, ReadsEveryKeyOfAGoodFile) {
  const PolicyNodeConfig config = FromYaml(R"(
scenario: /scenarios/cut_in.yaml
driver: teleop
rate_hz: 50
route_command_rate_hz: 2
announce_distance_m: 3
hold_without_pose: true
teleop:
  device: /dev/input/js1
  steer_axis: 4
  invert_steer: false
  steer_gain: 2.5
  throttle_axis: 5
  brake_axis: 6
  throttle_released: 0
  throttle_pressed: 32767
  brake_released: -32767
  brake_pressed: 100
  estop_button: 7
  mode_button: -1
)");
  EXPECT_EQ(config.scenario_path, "/scenarios/cut_in.yaml");
  EXPECT_EQ(config.driver, "teleop");
  EXPECT_DOUBLE_EQ(config.rate_hz, 50);
  EXPECT_DOUBLE_EQ(config.route_command_rate_hz, 2);
  EXPECT_DOUBLE_EQ(config.announce_distance_m, 3);
  EXPECT_TRUE(config.hold_without_pose);
  EXPECT_EQ(config.joystick_device, "/dev/input/js1");
  const TeleopConfig& t = config.teleop;
  EXPECT_EQ(t.steer_axis, 4);
  EXPECT_FALSE(t.invert_steer);
  EXPECT_DOUBLE_EQ(t.steer_gain, 2.5);
  EXPECT_EQ(t.throttle_axis, 5);
  EXPECT_EQ(t.brake_axis, 6);
  EXPECT_EQ(t.throttle.released, 0);
  EXPECT_EQ(t.throttle.pressed, 32767);
  EXPECT_EQ(t.brake.released, -32767);
  EXPECT_EQ(t.brake.pressed, 100);
  EXPECT_EQ(t.estop_button, 7);
  EXPECT_EQ(t.mode_button, -1);
}

TEST(PolicyNodeConfigFromConfig, AFileWithOnlyTheScenarioGivesTheStructsDefaults) {
  const PolicyNodeConfig config = FromYaml("scenario: /s.yaml\n");
  const PolicyNodeConfig code;
  EXPECT_EQ(config.driver, code.driver);
  EXPECT_DOUBLE_EQ(config.rate_hz, code.rate_hz);
  EXPECT_DOUBLE_EQ(config.route_command_rate_hz, code.route_command_rate_hz);
  EXPECT_DOUBLE_EQ(config.announce_distance_m, code.announce_distance_m);
  EXPECT_EQ(config.hold_without_pose, code.hold_without_pose);
  EXPECT_EQ(config.joystick_device, code.joystick_device);
  EXPECT_EQ(config.teleop.steer_axis, code.teleop.steer_axis);
  EXPECT_EQ(config.teleop.mode_button, code.teleop.mode_button);
}

TEST(PolicyNodeConfigFromConfig, TheShippedFileDrivesTheExpertOnCutIn) {
  const PolicyNodeConfig shipped = PolicyNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/policy.yaml");
  EXPECT_EQ(shipped.driver, "expert");
  EXPECT_EQ(shipped.scenario_path, std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/cut_in.yaml");
  EXPECT_DOUBLE_EQ(shipped.rate_hz, PolicyNodeConfig{}.rate_hz);
  EXPECT_FALSE(shipped.hold_without_pose);
}

TEST(PolicyNodeConfigFromConfig, ResolvesARelativeScenarioAgainstTheFilesFolder) {
  EXPECT_EQ(FromYaml("scenario: ../scenarios/a.yaml\n", "/etc/svr/config/policy.yaml").scenario_path,
            "/etc/svr/scenarios/a.yaml");
  EXPECT_EQ(FromYaml("scenario: /abs/a.yaml\n", "/etc/svr/config/policy.yaml").scenario_path, "/abs/a.yaml");
}

TEST(PolicyNodeConfigFromConfig, RequiresTheScenario) {
  EXPECT_THAT([] { FromYaml("driver: expert\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("policy.yaml: missing required key 'scenario'")));
}

TEST(PolicyNodeConfigFromConfig, RejectsAnUnknownKeyNamingFileKeyLineAndTheNearMiss) {
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nrate_hx: 20\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("policy.yaml: unknown key 'rate_hx' (line 2)")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nrate_hx: 20\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("did you mean 'rate_hz'?")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nteleop:\n  steer_axes: 1\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown key 'teleop.steer_axes' (line 3)")));
}

TEST(PolicyNodeConfigFromConfig, RejectsAnOutOfRangeValueWithTheRangeAndTheValue) {
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nrate_hz: 0.5\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("policy.yaml: key 'rate_hz' (line 2): expected a value in [1, 1000], got 0.5")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nannounce_distance_m: -1\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("key 'announce_distance_m' (line 2): expected a value in [0, 100], got -1")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nteleop:\n  steer_axis: 256\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("key 'teleop.steer_axis' (line 3): expected a value in [0, 255], got 256")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nteleop:\n  estop_button: -2\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("key 'teleop.estop_button' (line 3): expected a value in [-1, 255], got -2")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nteleop:\n  brake_pressed: 40000\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'teleop.brake_pressed' (line 3): expected a value in [-32767, 32767], got 40000")));
}

TEST(PolicyNodeConfigFromConfig, RejectsAnUnknownDriverListingTheKnownOnes) {
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\ndriver: learned\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "policy.yaml: key 'driver' (line 2): 'learned' is not a driver: use cruise, expert, cil or teleop")));
}

TEST(PolicyNodeConfigFromConfig, ReadsTheCilSectionWithTheModelRelativeToTheFile) {
  const PolicyNodeConfig config = FromYaml(R"(
scenario: /s.yaml
driver: cil
cil:
  model: ../models/policy.pt
  image_topic: /svr/real/camera/image
  max_image_age_s: 0.5
)",
                                           "/deploy/config/policy.cil.yaml");
  EXPECT_EQ(config.driver, "cil");
  EXPECT_EQ(config.cil.model_path, "/deploy/models/policy.pt");
  EXPECT_EQ(config.cil.image_topic, "/svr/real/camera/image");
  EXPECT_DOUBLE_EQ(config.cil.max_image_age_s, 0.5);
  const PolicyNodeConfig defaults = FromYaml("scenario: /s.yaml\ndriver: cil\n");
  EXPECT_EQ(defaults.cil.model_path, "");  // the node's --model then
  EXPECT_EQ(defaults.cil.image_topic, "/svr/ar/camera/image");
  EXPECT_DOUBLE_EQ(defaults.cil.max_image_age_s, 0.25);
}

TEST(PolicyNodeConfigFromConfig, RejectsACilImageTopicThatIsNoCameraAndAnAgeOfZero) {
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\ncil:\n  image_topic: /svr/virtual/camera/image\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'cil.image_topic' (line 3): '/svr/virtual/camera/image' is not a camera topic: use "
                  "/svr/ar/camera/image (AR) or /svr/real/camera/image (real)")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\ncil:\n  max_image_age_s: 0\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'cil.max_image_age_s' (line 3): expected a value in")));
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\ncil:\n  modle: x.pt\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("cil.modle")));
}

TEST(PolicyNodeConfigFromConfig, ReportsATeleopMappingValidateRefusesAtTheDevice) {
  EXPECT_THAT([] { FromYaml("scenario: /s.yaml\nteleop:\n  throttle_released: 5\n  throttle_pressed: 5\n"); },
              ThrowsMessage<ConfigError>(AllOf(
                  HasSubstr("policy.yaml: key 'teleop.device'"),
                  HasSubstr("teleop mapping: TeleopConfig.throttle: released and pressed must be different raw "
                            "values in [-32768, 32767], got 5 and 5"))));
}

TEST(PolicyNodeConfig, TimerPeriodsAreTheRatesInverseTruncatedToNanoseconds) {
  PolicyNodeConfig config;
  config.rate_hz = 20;
  config.route_command_rate_hz = 3;
  EXPECT_EQ(config.ControlPeriodNs(), 50'000'000);
  EXPECT_EQ(config.RouteCommandPeriodNs(), 333'333'333);  // 1e9 / 3 = 333333333.3
}

}  // namespace
}  // namespace svr::policy
