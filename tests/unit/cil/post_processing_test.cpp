// PostProcess (svr/cil/post_processing.h): CIL's three inference rules, each alone and in
// their order, and what Validate refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "svr/cil/post_processing.h"

namespace svr::cil {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kSlowMps = 0.3;  // below the default limit of 1 m/s

TEST(PostProcess, DropsABrakeBelowTheThreshold) {
  const Action action = PostProcess({0.2, 0.0, 0.09}, kSlowMps, {});
  EXPECT_DOUBLE_EQ(action.brake, 0.0);
  EXPECT_DOUBLE_EQ(action.steer, 0.2);
  EXPECT_DOUBLE_EQ(PostProcess({0.0, 0.0, 0.1}, kSlowMps, {}).brake, 0.1);  // at the threshold: kept
}

TEST(PostProcess, DropsTheBrakeWhenThrottleIsHigher) {
  const Action action = PostProcess({-0.5, 0.6, 0.5}, kSlowMps, {});
  EXPECT_DOUBLE_EQ(action.brake, 0.0);
  EXPECT_DOUBLE_EQ(action.throttle, 0.6);
  EXPECT_DOUBLE_EQ(action.steer, -0.5);
  // Brake at least the throttle: both stay.
  const Action braking = PostProcess({0.0, 0.4, 0.5}, kSlowMps, {});
  EXPECT_DOUBLE_EQ(braking.throttle, 0.4);
  EXPECT_DOUBLE_EQ(braking.brake, 0.5);
}

TEST(PostProcess, CutsThrottleAboveTheSpeedLimit) {
  PostProcessConfig config;
  config.speed_limit_mps = 0.5;
  const Action fast = PostProcess({0.1, 0.8, 0.0}, 0.51, config);
  EXPECT_DOUBLE_EQ(fast.throttle, 0.0);
  EXPECT_DOUBLE_EQ(fast.steer, 0.1);
  EXPECT_DOUBLE_EQ(PostProcess({0.1, 0.8, 0.0}, 0.5, config).throttle, 0.8);  // at the limit: kept
}

TEST(PostProcess, ComparesThrottleAndBrakeBeforeCuttingThrottle) {
  // Above the limit with throttle 0.8 > brake 0.3: the brake is dropped first (rule 2), then
  // the throttle (rule 3); the car coasts, as CIL's agent does.
  PostProcessConfig config;
  config.speed_limit_mps = 0.5;
  const Action action = PostProcess({0.0, 0.8, 0.3}, 0.7, config);
  EXPECT_DOUBLE_EQ(action.throttle, 0.0);
  EXPECT_DOUBLE_EQ(action.brake, 0.0);
}

TEST(PostProcessConfig, ValidateNamesTheField) {
  PostProcessConfig config;
  config.speed_limit_mps = 0;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("speed_limit_mps = 0")));
  config = PostProcessConfig{};
  config.brake_threshold = 1.5;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("brake_threshold = 1.5")));
}

}  // namespace
}  // namespace svr::cil
