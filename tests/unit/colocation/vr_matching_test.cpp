// The paper's VR matching error (MeasureVrMatching) on clouds whose answer is worked out by
// hand: virtual points at known heights above a flat real floor.

#include "svr/colocation/vr_matching.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace svr::colocation {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Float storage of the clouds: distances agree with the doubles below to ~1e-7 m.
constexpr double kTolM = 1e-6;

LidarPoint At(double x, double y, double z) {
  LidarPoint p;
  p.position = Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return p;
}

// A real floor z = 0: a 5 cm grid over [0, 2] x [0, 2] m (41 x 41 points).
std::vector<LidarPoint> Floor() {
  std::vector<LidarPoint> points;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 40; ++j) points.push_back(At(0.05 * i, 0.05 * j, 0.0));
  }
  return points;
}

TEST(MeasureVrMatching, MeanAndP95OfPointToPlaneDistancesWorkedOutByHand) {
  // Three virtual points far apart (one per voxel), 1, 2 and 6 cm above the floor: each one's
  // five nearest real points lie on z = 0, so its distances are its heights.
  // mean = (0.01 + 0.02 + 0.06) / 3 = 0.03 m; p95: index min(2, floor(0.95 * 3)) = 2 of the
  // sorted distances = 0.06 m.
  const std::vector<LidarPoint> virtual_points = {At(0.5, 0.5, 0.01), At(1.0, 1.0, 0.02), At(1.5, 0.5, 0.06)};
  const VrMatchingError error = MeasureVrMatching(Floor(), virtual_points);
  EXPECT_EQ(error.virtual_points, 3U);
  EXPECT_EQ(error.associated, 3U);
  EXPECT_NEAR(error.mean_m, 0.03, kTolM);
  EXPECT_NEAR(error.p95_m, 0.06, kTolM);
}

TEST(MeasureVrMatching, VirtualPointsWithoutARealPlaneAreNotAssociated) {
  // (5, 5) has no real point within 0.3 m (a virtual agent the real world lacks); a point
  // 0.45 m above the floor has fewer than five real neighbours within 0.3 m.
  const std::vector<LidarPoint> virtual_points = {At(1.0, 1.0, 0.02), At(5.0, 5.0, 0.0), At(1.0, 0.5, 0.45)};
  const VrMatchingError error = MeasureVrMatching(Floor(), virtual_points);
  EXPECT_EQ(error.virtual_points, 3U);
  EXPECT_EQ(error.associated, 1U);
  EXPECT_NEAR(error.mean_m, 0.02, kTolM);
}

TEST(MeasureVrMatching, FartherThanMaxDistanceIsNoCounterpart) {
  VrMatchingOptions options;
  options.max_distance_m = 0.03;  // the 6 cm point is then a different object
  const std::vector<LidarPoint> virtual_points = {At(0.5, 0.5, 0.01), At(1.5, 0.5, 0.06)};
  const VrMatchingError error = MeasureVrMatching(Floor(), virtual_points, options);
  EXPECT_EQ(error.associated, 1U);
  EXPECT_NEAR(error.mean_m, 0.01, kTolM);
}

TEST(MeasureVrMatching, NonFinitePointsAreIgnored) {
  std::vector<LidarPoint> real = Floor();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  LidarPoint bad;
  bad.position = Eigen::Vector3f(nan, 0.f, 0.f);
  real.push_back(bad);
  const std::vector<LidarPoint> virtual_points = {At(1.0, 1.0, 0.02), bad};
  const VrMatchingError error = MeasureVrMatching(real, virtual_points);
  EXPECT_EQ(error.virtual_points, 1U);
  EXPECT_EQ(error.associated, 1U);
  EXPECT_NEAR(error.mean_m, 0.02, kTolM);
}

TEST(MeasureVrMatching, EmptyCloudsGiveNoAssociation) {
  const VrMatchingError error = MeasureVrMatching({}, {At(1, 1, 0)});
  EXPECT_EQ(error.associated, 0U);
  EXPECT_EQ(error.mean_m, 0.0);
}

TEST(MeasureVrMatching, RejectsOptionsOutOfRange) {
  VrMatchingOptions options;
  options.neighbours = 2;
  EXPECT_THAT([&] { MeasureVrMatching(Floor(), {}, options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("neighbours in [3, 8]")));
  options = {};
  options.virtual_voxel_m = 0;
  EXPECT_THAT([&] { MeasureVrMatching(Floor(), {}, options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("options out of range")));
}

}  // namespace
}  // namespace svr::colocation
