// DriveActionLatch: the applied steer scaled and clamped, non-finite values ignored, parts
// older (or newer) than the age limit taken as 0.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "svr/synthesis/drive_action_latch.h"

namespace svr::synthesis {
namespace {

constexpr double kMaxSteerRad = 0.4;
constexpr double kMaxAgeS = 0.5;
constexpr std::int64_t kT0Ns = 10'000'000'000;  // 10 s
constexpr std::int64_t kMsNs = 1'000'000;

TEST(DriveActionLatch, BeforeAnyActionPredictsStandingStill) {
  const DriveActionLatch latch(kMaxSteerRad, kMaxAgeS);
  const DriveAction action = latch.At(kT0Ns);
  EXPECT_EQ(action.speed_mps, 0.0);
  EXPECT_EQ(action.steer_rad, 0.0);
}

TEST(DriveActionLatch, ScalesTheAppliedSteerAndClampsItToFull) {
  DriveActionLatch latch(kMaxSteerRad, kMaxAgeS);
  latch.SetAppliedSteer(kT0Ns, 0.5);
  EXPECT_DOUBLE_EQ(latch.At(kT0Ns).steer_rad, 0.2);  // 0.5 * 0.4 rad
  latch.SetAppliedSteer(kT0Ns, -3.0);
  EXPECT_DOUBLE_EQ(latch.At(kT0Ns).steer_rad, -kMaxSteerRad);  // clamped to -1
}

TEST(DriveActionLatch, IgnoresNonFiniteValues) {
  DriveActionLatch latch(kMaxSteerRad, kMaxAgeS);
  latch.SetSpeed(kT0Ns, 1.5);
  latch.SetAppliedSteer(kT0Ns, 0.25);
  latch.SetSpeed(kT0Ns + kMsNs, std::numeric_limits<double>::quiet_NaN());
  latch.SetAppliedSteer(kT0Ns + kMsNs, std::numeric_limits<double>::infinity());
  const DriveAction action = latch.At(kT0Ns);
  EXPECT_DOUBLE_EQ(action.speed_mps, 1.5);
  EXPECT_DOUBLE_EQ(action.steer_rad, 0.1);
}

TEST(DriveActionLatch, UsesEachPartOnlyWithinTheAgeLimitEitherSide) {
  DriveActionLatch latch(kMaxSteerRad, kMaxAgeS);
  latch.SetSpeed(kT0Ns, 2.0);
  latch.SetAppliedSteer(kT0Ns + 400 * kMsNs, 1.0);
  // At t0 + 0.5 s: the speed is 0.5 s old (at the limit, used), the steer 0.1 s.
  DriveAction action = latch.At(kT0Ns + 500 * kMsNs);
  EXPECT_DOUBLE_EQ(action.speed_mps, 2.0);
  EXPECT_DOUBLE_EQ(action.steer_rad, kMaxSteerRad);
  // At t0 + 0.6 s the speed is too old; the steer (0.2 s) still counts.
  action = latch.At(kT0Ns + 600 * kMsNs);
  EXPECT_EQ(action.speed_mps, 0.0);
  EXPECT_DOUBLE_EQ(action.steer_rad, kMaxSteerRad);
  // A frame 0.6 s before the speed's stamp is as far from it.
  EXPECT_EQ(latch.At(kT0Ns - 600 * kMsNs).speed_mps, 0.0);
}

TEST(DriveActionLatch, RefusesLimitsThatAreNotPositiveNamingThem) {
  using ::testing::HasSubstr;
  using ::testing::ThrowsMessage;
  EXPECT_THAT([] { DriveActionLatch latch(0.0, kMaxAgeS); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("max_steer_rad must be finite and > 0, got 0")));
  EXPECT_THAT([] { DriveActionLatch latch(kMaxSteerRad, -1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("max_age_s must be finite and > 0, got -1")));
}

}  // namespace
}  // namespace svr::synthesis
