// CilPolicy: decides from a valid image with the command's branch and CIL's post-processing;
// brakes, counting why, without an image, on a stale one, on an image of the wrong size, type
// or none at all, and on a non-finite speed; never throws from Decide; a model that cannot be
// loaded is a clear error. The model is made here: a freshly built, seeded small network
// saved with cil::SaveModel (random weights: plumbing, not driving).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "svr/cil/inference.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "svr/policy/cil_policy.h"

namespace svr::policy {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr std::int64_t kNow = 5'000'000'000;
constexpr double kTargetSpeed = 0.5;

// A scratch folder per test binary run.
std::string Scratch() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "/cil_policy_test_" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// A seeded network of 1/16 of CIL's width (a few thousand weights: fast), saved once.
const std::string& ModelPath() {
  static const std::string path = [] {
    torch::set_num_threads(1);
    torch::manual_seed(7);
    cil::NetworkConfig config;
    config.width_multiplier = 0.0625;
    cil::CilNetwork network(config);
    const std::string p = Scratch() + "/policy.pt";
    cil::SaveModel(network, p);
    return p;
  }();
  return path;
}

CilPolicyConfig Config() {
  CilPolicyConfig config;
  config.model_path = ModelPath();
  config.target_speed_mps = kTargetSpeed;
  return config;
}

cv::Mat RandomImage(std::uint64_t seed, int width = 320, int height = 240, int type = CV_8UC3) {
  cv::Mat image(height, width, type);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

PolicyInput InputWith(const cv::Mat& image, std::int64_t stamp_ns, HighLevelCommand command,
                      double speed = 0.3) {
  PolicyInput input;
  input.now_ns = kNow;
  input.ego_speed_mps = speed;
  input.command = command;
  input.camera = CameraImage{image, stamp_ns};
  return input;
}

void ExpectBrake(const DriveDecision& decision, const char* reason) {
  EXPECT_EQ(decision.actuators.brake, 1.0);
  EXPECT_EQ(decision.actuators.throttle, 0.0);
  EXPECT_EQ(decision.actuators.steer, 0.0);
  EXPECT_EQ(decision.reason, reason);
}

TEST(CilPolicy, IsTheNonPrivilegedCilDriver) {
  CilPolicy policy(Config());
  EXPECT_EQ(policy.name(), "cil");
  EXPECT_FALSE(policy.privileged());
  EXPECT_DOUBLE_EQ(policy.network_config().width_multiplier, 0.0625);
}

TEST(CilPolicy, DecidesFromAValidImageWithActuatorsInRangeAndTheCommandItFollowed) {
  CilPolicy policy(Config());
  const DriveDecision decision = policy.Decide(InputWith(RandomImage(1), kNow - 50'000'000, HighLevelCommand::kLeft));
  EXPECT_EQ(decision.reason, "cil left");
  EXPECT_EQ(decision.command, HighLevelCommand::kLeft);
  EXPECT_TRUE(std::isfinite(decision.actuators.steer));
  EXPECT_GE(decision.actuators.steer, -1.0);
  EXPECT_LE(decision.actuators.steer, 1.0);
  EXPECT_GE(decision.actuators.throttle, 0.0);
  EXPECT_LE(decision.actuators.throttle, 1.0);
  EXPECT_GE(decision.actuators.brake, 0.0);
  EXPECT_LE(decision.actuators.brake, 1.0);
  ASSERT_TRUE(policy.last_network_decision().has_value());
  const CilPolicyStats stats = policy.stats();
  EXPECT_EQ(stats.decisions, 1U);
  EXPECT_GT(stats.decide_p50_ms, 0.0);
  EXPECT_GE(stats.decide_p99_ms, stats.decide_p50_ms);
}

// The branch follows the command: each command's action is what the inference gives for that
// command's CIL branch on the same inputs, and the four random branches differ.
TEST(CilPolicy, EachCommandSelectsItsOwnBranch) {
  CilPolicy policy(Config());
  cil::InferenceConfig reference_config;
  reference_config.post_processing.speed_limit_mps = kTargetSpeed;
  cil::CilInference reference(ModelPath(), reference_config);
  const cv::Mat image = RandomImage(2);
  std::vector<double> steers;
  for (const HighLevelCommand command : {HighLevelCommand::kFollowLane, HighLevelCommand::kLeft,
                                         HighLevelCommand::kRight, HighLevelCommand::kStraight}) {
    const DriveDecision decision = policy.Decide(InputWith(image, kNow, command));
    const cil::Decision expected = reference.Decide(image, 0.3, cil::FromHighLevelCommand(command));
    EXPECT_EQ(decision.actuators.steer, expected.action.steer) << scenario::ToString(command);
    EXPECT_EQ(decision.actuators.throttle, expected.action.throttle) << scenario::ToString(command);
    EXPECT_EQ(decision.actuators.brake, expected.action.brake) << scenario::ToString(command);
    steers.push_back(policy.last_network_decision()->network.steer);
  }
  for (std::size_t i = 0; i < steers.size(); ++i) {
    for (std::size_t j = i + 1; j < steers.size(); ++j) EXPECT_NE(steers[i], steers[j]) << i << " vs " << j;
  }
}

// CIL's post-processing with the target speed: above it the throttle is cut.
TEST(CilPolicy, CutsTheThrottleAboveTheTargetSpeed) {
  CilPolicy policy(Config());
  const cv::Mat image = RandomImage(3);
  const DriveDecision fast = policy.Decide(InputWith(image, kNow, HighLevelCommand::kFollowLane, 2 * kTargetSpeed));
  ASSERT_TRUE(policy.last_network_decision().has_value());
  EXPECT_GT(policy.last_network_decision()->network.throttle, 0.0);  // a sigmoid: never exactly 0
  EXPECT_EQ(fast.actuators.throttle, 0.0);
}

TEST(CilPolicy, BrakesWithoutAnImageNeverDrivingBlind) {
  CilPolicy policy(Config());
  PolicyInput input;
  input.now_ns = kNow;
  input.ego_speed_mps = 0.4;
  input.command = HighLevelCommand::kRight;
  const DriveDecision decision = policy.Decide(input);
  ExpectBrake(decision, kCilNoImageReason);
  EXPECT_EQ(decision.command, HighLevelCommand::kRight);
  EXPECT_EQ(policy.stats().braked_no_image, 1U);
  EXPECT_EQ(policy.stats().decisions, 0U);
  EXPECT_FALSE(policy.last_network_decision().has_value());
}

// max_image_age_s 0.25: 0.25 s old still drives, 0.3 s old or 0.3 s ahead of now brakes.
TEST(CilPolicy, BrakesOnAnImageOlderThanTheMaxAgeOrStampedThatFarAhead) {
  CilPolicy policy(Config());
  const cv::Mat image = RandomImage(4);
  EXPECT_EQ(policy.Decide(InputWith(image, kNow - 250'000'000, HighLevelCommand::kFollowLane)).reason,
            "cil follow_lane");
  ExpectBrake(policy.Decide(InputWith(image, kNow - 300'000'000, HighLevelCommand::kFollowLane)),
              kCilStaleImageReason);
  ExpectBrake(policy.Decide(InputWith(image, kNow + 300'000'000, HighLevelCommand::kFollowLane)),
              kCilStaleImageReason);
  const CilPolicyStats stats = policy.stats();
  EXPECT_EQ(stats.braked_stale_image, 2U);
  EXPECT_EQ(stats.decisions, 1U);
}

TEST(CilPolicy, CountsWrongSizeWrongTypeAndEmptyImagesAndBrakesWithoutThrowing) {
  CilPolicy policy(Config());
  DriveDecision decision;
  EXPECT_NO_THROW(decision = policy.Decide(InputWith(RandomImage(5, 160, 120), kNow, HighLevelCommand::kLeft)));
  ExpectBrake(decision, kCilBadImageReason);
  EXPECT_NO_THROW(decision = policy.Decide(InputWith(RandomImage(5, 320, 240, CV_8UC1), kNow, HighLevelCommand::kLeft)));
  ExpectBrake(decision, kCilBadImageReason);
  EXPECT_NO_THROW(decision = policy.Decide(InputWith(cv::Mat(240, 320, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5)), kNow,
                                                     HighLevelCommand::kLeft)));
  ExpectBrake(decision, kCilBadImageReason);
  EXPECT_NO_THROW(decision = policy.Decide(InputWith(cv::Mat(), kNow, HighLevelCommand::kLeft)));
  ExpectBrake(decision, kCilBadImageReason);
  const CilPolicyStats stats = policy.stats();
  EXPECT_EQ(stats.rejected_size, 1U);
  EXPECT_EQ(stats.rejected_type, 2U);
  EXPECT_EQ(stats.rejected_empty, 1U);
  EXPECT_EQ(stats.rejected_images(), 4U);
  EXPECT_EQ(stats.decisions, 0U);
}

TEST(CilPolicy, ChecksImagesInTheOrderEmptyTypeSize) {
  EXPECT_EQ(CheckCameraImage(cv::Mat()), ImageProblem::kEmpty);
  EXPECT_EQ(CheckCameraImage(cv::Mat(10, 10, CV_8UC1)), ImageProblem::kWrongType);
  EXPECT_EQ(CheckCameraImage(cv::Mat(240, 321, CV_8UC3)), ImageProblem::kWrongSize);
  EXPECT_EQ(CheckCameraImage(cv::Mat(240, 320, CV_8UC3)), ImageProblem::kNone);
  EXPECT_THAT(DescribeCameraImage(cv::Mat(120, 160, CV_8UC3)),
              HasSubstr("160 x 120, 3 channels of depth 0 (the network takes 320 x 240"));
}

TEST(CilPolicy, BrakesOnANonFiniteSpeedAndNeverOutputsNaN) {
  CilPolicy policy(Config());
  const cv::Mat image = RandomImage(6);
  for (const double speed : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    const DriveDecision decision = policy.Decide(InputWith(image, kNow, HighLevelCommand::kStraight, speed));
    ExpectBrake(decision, kCilBadSpeedReason);
  }
  EXPECT_EQ(policy.stats().non_finite_speed, 2U);
  EXPECT_EQ(policy.stats().decisions, 0U);
}

TEST(CilPolicy, AMissingOrMalformedModelIsAClearError) {
  CilPolicyConfig missing = Config();
  missing.model_path = Scratch() + "/no_such_model.pt";
  EXPECT_THAT([&] { CilPolicy policy(missing); },
              ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("cannot load the CIL model '" + missing.model_path + "'"))));
  CilPolicyConfig garbage = Config();
  garbage.model_path = Scratch() + "/garbage.pt";
  std::ofstream(garbage.model_path) << "not a torch archive";
  std::ofstream(garbage.model_path + ".json") << "{\"format\": 1}";
  EXPECT_THAT([&] { CilPolicy policy(garbage); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cannot load the CIL model '" + garbage.model_path + "'")));
}

TEST(CilPolicyConfig, ValidateNamesTheFieldAndValue) {
  CilPolicyConfig config = Config();
  config.max_image_age_s = 0;
  EXPECT_THAT([&] { config.Validate(); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("CilPolicyConfig.max_image_age_s must be in (0, 10] s (got 0)")));
  config = Config();
  config.target_speed_mps = -1;
  EXPECT_THAT([&] { config.Validate(); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("CilPolicyConfig.target_speed_mps must be finite and > 0 m/s (got -1)")));
  config = Config();
  config.model_path.clear();
  EXPECT_THAT([&] { config.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("CilPolicyConfig.model_path is empty")));
}

}  // namespace
}  // namespace svr::policy
