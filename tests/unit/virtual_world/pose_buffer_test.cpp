#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/virtual_world/pose_buffer.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kMs = 1'000'000;
// Interpolation is a handful of double operations on values of order 1: 1e-12 is far above
// their rounding and far below any error a wrong formula would make.
constexpr double kTol = 1e-12;

PoseSample At(std::int64_t t_ns, double x, double y, double yaw) {
  PoseSample s;
  s.t_ns = t_ns;
  s.p_virtual_base = Eigen::Vector3d(x, y, 0.1);
  s.q_virtual_base = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

TEST(PoseBuffer, InterpolatesPositionLinearlyAndRotationBySlerp) {
  PoseBuffer buffer;
  ASSERT_EQ(buffer.Push(At(0, 0, 0, 0)), PushResult::kAccepted);
  ASSERT_EQ(buffer.Push(At(100 * kMs, 1, 2, kPi / 2)), PushResult::kAccepted);
  const PoseLookup mid = buffer.At(25 * kMs);
  ASSERT_EQ(mid.status, PoseStatus::kInterpolated);
  ASSERT_TRUE(mid.pose);
  // A quarter of the way: position (0.25, 0.5); slerp of 0..90 deg about z: 22.5 deg.
  EXPECT_NEAR(mid.pose->p_virtual_base.x(), 0.25, kTol);
  EXPECT_NEAR(mid.pose->p_virtual_base.y(), 0.5, kTol);
  EXPECT_NEAR(mid.pose->Yaw(), kPi / 8, kTol);
  EXPECT_EQ(mid.pose->t_ns, 25 * kMs);
  EXPECT_EQ(mid.age_ns, -75 * kMs);
  // Exactly on a sample: that sample.
  const PoseLookup on = buffer.At(100 * kMs);
  ASSERT_TRUE(on.pose);
  EXPECT_NEAR(on.pose->p_virtual_base.x(), 1.0, kTol);
  EXPECT_NEAR(on.pose->Yaw(), kPi / 2, kTol);
}

TEST(PoseBuffer, SlerpTakesTheShortWayAcrossPlusMinusPi) {
  PoseBuffer buffer;
  buffer.Push(At(0, 0, 0, kPi - 0.1));
  buffer.Push(At(10 * kMs, 0, 0, -kPi + 0.1));
  // Through +-pi, not through 0: halfway is pi.
  EXPECT_NEAR(std::abs(buffer.At(5 * kMs).pose->Yaw()), kPi, 1e-9);
}

TEST(PoseBuffer, ExtrapolatesWithTheNewestTwistWithinTheHorizon) {
  PoseBufferConfig config;
  config.extrapolation_horizon_ns = 100 * kMs;
  PoseBuffer buffer(config);
  buffer.Push(At(0, 0, 0, 0));
  PoseSample newest = At(100 * kMs, 1, 0, 0);
  newest.v_virtual_base = Eigen::Vector3d(0.5, 0.2, 0);
  newest.w_virtual_base = Eigen::Vector3d(0, 0, 0.4);
  buffer.Push(newest);
  const PoseLookup ahead = buffer.At(150 * kMs);
  ASSERT_EQ(ahead.status, PoseStatus::kExtrapolated);
  ASSERT_TRUE(ahead.pose);
  // 50 ms at (0.5, 0.2) m/s and 0.4 rad/s: +(0.025, 0.01) m, +0.02 rad.
  EXPECT_NEAR(ahead.pose->p_virtual_base.x(), 1.025, kTol);
  EXPECT_NEAR(ahead.pose->p_virtual_base.y(), 0.01, kTol);
  EXPECT_NEAR(ahead.pose->Yaw(), 0.02, kTol);
  EXPECT_EQ(ahead.age_ns, 50 * kMs);
  EXPECT_EQ(buffer.At(200 * kMs).status, PoseStatus::kExtrapolated);  // the horizon itself
}

TEST(PoseBuffer, ReportsStaleBeyondTheHorizonWithoutAPose) {
  PoseBufferConfig config;
  config.extrapolation_horizon_ns = 100 * kMs;
  PoseBuffer buffer(config);
  PoseSample s = At(0, 1, 1, 0);
  s.v_virtual_base = Eigen::Vector3d(1, 0, 0);
  buffer.Push(s);
  const PoseLookup late = buffer.At(100 * kMs + 1);
  EXPECT_EQ(late.status, PoseStatus::kStale);
  EXPECT_FALSE(late.pose);
  EXPECT_EQ(late.age_ns, 100 * kMs + 1);
  EXPECT_EQ(buffer.stats().stale_queries, 1U);
  EXPECT_STREQ(ToString(late.status), "stale");
}

TEST(PoseBuffer, TransformAtIsTheLookedUpPoseOrNone) {
  PoseBuffer buffer;
  EXPECT_FALSE(buffer.X_virtual_base_at(0));
  ASSERT_EQ(buffer.Push(At(0, 1.0, 2.0, 0.0)), PushResult::kAccepted);
  ASSERT_EQ(buffer.Push(At(100'000'000, 3.0, 2.0, 0.0)), PushResult::kAccepted);
  const std::optional<Eigen::Isometry3d> X = buffer.X_virtual_base_at(50'000'000);
  ASSERT_TRUE(X);
  EXPECT_TRUE(X->isApprox(buffer.At(50'000'000).pose->X_virtual_base()));
  EXPECT_NEAR(X->translation().x(), 2.0, 1e-12);
  EXPECT_FALSE(buffer.X_virtual_base_at(-1));  // before the history
}

TEST(PoseBuffer, NoPoseWhenEmptyOrBeforeTheHistory) {
  PoseBuffer buffer;
  EXPECT_EQ(buffer.At(0).status, PoseStatus::kEmpty);
  buffer.Push(At(50 * kMs, 0, 0, 0));
  const PoseLookup before = buffer.At(49 * kMs);
  EXPECT_EQ(before.status, PoseStatus::kBeforeHistory);
  EXPECT_FALSE(before.pose);
}

TEST(PoseBuffer, RejectsAndCountsOutOfOrderDuplicateAndNonFiniteSamples) {
  PoseBuffer buffer;
  EXPECT_EQ(buffer.Push(At(100 * kMs, 0, 0, 0)), PushResult::kAccepted);
  EXPECT_EQ(buffer.Push(At(50 * kMs, 9, 9, 0)), PushResult::kRejectedOutOfOrder);
  EXPECT_EQ(buffer.Push(At(100 * kMs, 9, 9, 0)), PushResult::kRejectedDuplicate);
  PoseSample nan = At(200 * kMs, std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_EQ(buffer.Push(nan), PushResult::kRejectedNonFinite);
  PoseSample bad_velocity = At(200 * kMs, 0, 0, 0);
  bad_velocity.w_virtual_base.z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(buffer.Push(bad_velocity), PushResult::kRejectedNonFinite);
  PoseSample not_unit = At(200 * kMs, 0, 0, 0);
  not_unit.q_virtual_base.coeffs() *= 2.0;
  EXPECT_EQ(buffer.Push(not_unit), PushResult::kRejectedNonFinite);
  // Finite but no place (the x = y = 1e30 that made the ray tracer abort), or a rate that
  // extrapolates out of every world.
  EXPECT_EQ(buffer.Push(At(200 * kMs, 1e30, 1e30, 0)), PushResult::kRejectedOutOfRange);
  EXPECT_EQ(buffer.Push(At(200 * kMs, 0, -2 * kMaxPoseCoordinateM, 0)), PushResult::kRejectedOutOfRange);
  PoseSample fast = At(200 * kMs, 0, 0, 0);
  fast.v_virtual_base.x() = 1e20;
  EXPECT_EQ(buffer.Push(fast), PushResult::kRejectedOutOfRange);
  PoseSample spinning = At(200 * kMs, 0, 0, 0);
  spinning.w_virtual_base.z() = 2 * kMaxPoseRate;
  EXPECT_EQ(buffer.Push(spinning), PushResult::kRejectedOutOfRange);
  EXPECT_EQ(buffer.stats().rejected_out_of_range, 4U);
  EXPECT_EQ(buffer.size(), 1U);
  EXPECT_EQ(buffer.stats().accepted, 1U);
  EXPECT_EQ(buffer.stats().rejected_out_of_order, 1U);
  EXPECT_EQ(buffer.stats().rejected_duplicate, 1U);
  EXPECT_EQ(buffer.stats().rejected_non_finite, 3U);
  // The rejected samples left no trace: the pose is still the first one.
  EXPECT_NEAR(buffer.At(100 * kMs).pose->p_virtual_base.x(), 0.0, kTol);
}

TEST(PoseBuffer, DropsSamplesOlderThanTheHistory) {
  PoseBufferConfig config;
  config.history_ns = 1000 * kMs;
  PoseBuffer buffer(config);
  for (int i = 0; i <= 30; ++i) buffer.Push(At(i * 100 * kMs, i, 0, 0));
  // Newest at 3 s; kept: 2.0 s .. 3.0 s = 11 samples.
  EXPECT_EQ(buffer.size(), 11U);
  EXPECT_EQ(buffer.At(1900 * kMs).status, PoseStatus::kBeforeHistory);
  EXPECT_EQ(buffer.At(2000 * kMs).status, PoseStatus::kInterpolated);
}

TEST(PoseBuffer, RejectsAnInvalidConfigNamingTheField) {
  PoseBufferConfig config;
  config.extrapolation_horizon_ns = -1;
  try {
    PoseBuffer buffer(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("extrapolation_horizon_ns must be >= 0, got -1"));
  }
}

}  // namespace
}  // namespace svr::virtual_world
