#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/virtual_world/passthrough_feed.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0Ns = 5'000 * kMs;

PhysicalPoseSample SampleAt(std::int64_t t_ns, double x_m) {
  PhysicalPoseSample sample;
  sample.t_ns = t_ns;
  sample.X_physical_base.translation() = Eigen::Vector3d(x_m, 0, 0);
  return sample;
}

PassthroughConfig ShiftedBy(double x_m) {
  PassthroughConfig config;
  config.X_virtual_physical = PlanarTransform(x_m, 0, 0);
  return config;
}

TEST(PassthroughFeed, DropsSamplesUntilCalibrated) {
  PassthroughFeed feed;
  EXPECT_FALSE(feed.calibrated());
  const FeedOutcome dropped = feed.Push(SampleAt(kT0Ns, 1.0));
  EXPECT_EQ(dropped.result, FeedResult::kNotCalibrated);
  EXPECT_TRUE(dropped.released.empty());
  EXPECT_TRUE(feed.Calibrate(ShiftedBy(10.0)));
  // The dropped sample's stamp is not remembered: the same stamp is fed now.
  const FeedOutcome fed = feed.Push(SampleAt(kT0Ns, 1.0));
  EXPECT_EQ(fed.result, FeedResult::kFed);
  ASSERT_EQ(fed.released.size(), 1U);
  EXPECT_EQ(fed.released[0].t_ns, kT0Ns);
  EXPECT_DOUBLE_EQ(fed.released[0].p_virtual_base.x(), 11.0);  // 1 m in P + the 10 m offset
}

TEST(PassthroughFeed, TheFirstCalibrationWins) {
  PassthroughFeed feed;
  EXPECT_TRUE(feed.Calibrate(ShiftedBy(10.0)));
  EXPECT_FALSE(feed.Calibrate(ShiftedBy(-3.0)));
  const FeedOutcome fed = feed.Push(SampleAt(kT0Ns, 1.0));
  ASSERT_EQ(fed.released.size(), 1U);
  EXPECT_DOUBLE_EQ(fed.released[0].p_virtual_base.x(), 11.0);
}

TEST(PassthroughFeed, DropsRepeatedAndOlderSamplesKeepingTheFirst) {
  PassthroughFeed feed;
  feed.Calibrate(ShiftedBy(0.0));
  ASSERT_EQ(feed.Push(SampleAt(kT0Ns, 1.0)).result, FeedResult::kFed);
  // The sim holding its start repeats its first sample.
  const FeedOutcome repeated = feed.Push(SampleAt(kT0Ns, 2.0));
  EXPECT_EQ(repeated.result, FeedResult::kRepeatedOrOld);
  EXPECT_TRUE(repeated.released.empty());
  EXPECT_EQ(feed.Push(SampleAt(kT0Ns - kMs, 2.0)).result, FeedResult::kRepeatedOrOld);
  const FeedOutcome next = feed.Push(SampleAt(kT0Ns + 20 * kMs, 3.0));
  EXPECT_EQ(next.result, FeedResult::kFed);
  ASSERT_EQ(next.released.size(), 1U);
  EXPECT_DOUBLE_EQ(next.released[0].p_virtual_base.x(), 3.0);
}

// Ground truth at x = 1e20 made the virtual world abort in the ray tracer; such a sample is
// dropped, and its stamp is not remembered (the next good sample goes through).
TEST(PassthroughFeed, DropsImplausibleSamples) {
  PassthroughFeed feed;
  feed.Calibrate(ShiftedBy(0.0));
  EXPECT_EQ(feed.Push(SampleAt(kT0Ns, 1e20)).result, FeedResult::kImplausible);
  EXPECT_EQ(feed.Push(SampleAt(kT0Ns, std::nan(""))).result, FeedResult::kImplausible);
  PhysicalPoseSample fast = SampleAt(kT0Ns, 1.0);
  fast.v_physical_base.y() = 1e30;
  EXPECT_EQ(feed.Push(fast).result, FeedResult::kImplausible);
  PhysicalPoseSample broken_rotation = SampleAt(kT0Ns, 1.0);
  broken_rotation.X_physical_base.linear()(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(feed.Push(broken_rotation).result, FeedResult::kImplausible);
  const FeedOutcome good = feed.Push(SampleAt(kT0Ns, 1.0));
  EXPECT_EQ(good.result, FeedResult::kFed);
  ASSERT_EQ(good.released.size(), 1U);
  EXPECT_DOUBLE_EQ(good.released[0].p_virtual_base.x(), 1.0);
}

TEST(PassthroughFeed, AFedSampleHeldBackByTheLatencyReleasesNothingYet) {
  PassthroughConfig config = ShiftedBy(0.0);
  config.latency_ns = 50 * kMs;
  PassthroughFeed feed;
  feed.Calibrate(config);
  const FeedOutcome held = feed.Push(SampleAt(kT0Ns, 1.0));
  EXPECT_EQ(held.result, FeedResult::kFed);
  EXPECT_TRUE(held.released.empty());
  // Released once its stamp + latency is reached, with its own stamp; the new one waits.
  const FeedOutcome later = feed.Push(SampleAt(kT0Ns + 50 * kMs, 2.0));
  ASSERT_EQ(later.released.size(), 1U);
  EXPECT_EQ(later.released[0].t_ns, kT0Ns);
}

TEST(PassthroughFeed, AnInvalidCalibrationThrowsAndLeavesItUncalibrated) {
  PassthroughConfig config;
  config.latency_ns = -1;
  PassthroughFeed feed;
  try {
    feed.Calibrate(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("latency_ns must be >= 0"));
  }
  EXPECT_FALSE(feed.calibrated());
}

}  // namespace
}  // namespace svr::virtual_world
