#include "svr/vehicle/footprint.h"

#include <gtest/gtest.h>

#include <cmath>

namespace svr::vehicle {
namespace {

/// Distances are a few products and a square root of numbers of order 1 m: exact to a few ulp,
/// ~1e-15 m. 1e-12 m is well above that and far below the 1e-6 m gaps the tests resolve.
constexpr double kDistanceTolerance_m = 1e-12;

/// Gap used for "just touching" cases: a micrometre, far above rounding (~1e-15 m) and far
/// below any physical clearance that matters for a 0.3 m robot.
constexpr double kGap_m = 1e-6;

Footprint Box(double cx, double cy, double yaw, double half_length, double half_width) {
  Footprint f;
  f.center = Eigen::Vector2d(cx, cy);
  f.yaw = yaw;
  f.half_length = half_length;
  f.half_width = half_width;
  return f;
}

TEST(FootprintOf, PlacesTheBodyBoxAheadOfTheRearAxle) {
  VehicleState s;
  s.x = 1.0;
  s.y = 2.0;
  s.yaw = M_PI / 2;  // heading +y
  const Footprint f = FootprintOf(s, VehicleParams{});
  // Centre 0.1 m ahead of the rear axle: (1, 2.1); 0.322 x 0.220 m, so the front-left corner
  // is 0.161 ahead and 0.110 to the left (-x when heading +y): (0.89, 2.261).
  EXPECT_NEAR(f.center.x(), 1.0, 1e-15);
  EXPECT_NEAR(f.center.y(), 2.1, 1e-15);
  EXPECT_EQ(f.half_length, 0.161);
  EXPECT_EQ(f.half_width, 0.110);
  const auto corners = f.Corners();
  EXPECT_NEAR(corners[0].x(), 0.89, 1e-15);
  EXPECT_NEAR(corners[0].y(), 2.261, 1e-15);
  EXPECT_NEAR(corners[2].x(), 1.11, 1e-15);   // rear-right
  EXPECT_NEAR(corners[2].y(), 1.939, 1e-15);
}

TEST(Overlaps, AxisAlignedBoxesTouchingFaceToFaceOverlap) {
  // Half lengths 1 + 1 = 2 = the centre distance, all exact in binary: the faces touch.
  const Footprint a = Box(0, 0, 0, 1.0, 0.5);
  EXPECT_TRUE(Overlaps(a, Box(2.0, 0, 0, 1.0, 0.5)));
  EXPECT_EQ(Distance(a, Box(2.0, 0, 0, 1.0, 0.5)), 0.0);
  EXPECT_FALSE(Overlaps(a, Box(2.0 + kGap_m, 0, 0, 1.0, 0.5)));
  EXPECT_NEAR(Distance(a, Box(2.0 + kGap_m, 0, 0, 1.0, 0.5)), kGap_m, kDistanceTolerance_m);
  EXPECT_TRUE(Overlaps(a, Box(0.5, 0.2, 0, 0.1, 0.1)));  // one inside the other
}

TEST(Overlaps, RotatedCornerAgainstAFaceIsSeparatedByTheFaceNormal) {
  // A: unit half-square at the origin. B: unit half-square rotated 45 deg, its corner pointing
  // at A's right face (x = 1); the corner is sqrt(2) from B's centre, so B at
  // x = 1 + sqrt(2) + gap keeps the gap between corner and face.
  const Footprint a = Box(0, 0, 0, 1.0, 1.0);
  const double touch = 1.0 + std::sqrt(2.0);
  EXPECT_FALSE(Overlaps(a, Box(touch + kGap_m, 0.3, M_PI / 4, 1.0, 1.0)));
  EXPECT_TRUE(Overlaps(a, Box(touch - kGap_m, 0.3, M_PI / 4, 1.0, 1.0)));
  EXPECT_NEAR(Distance(a, Box(touch + kGap_m, 0.3, M_PI / 4, 1.0, 1.0)), kGap_m,
              kDistanceTolerance_m);
  EXPECT_EQ(Distance(a, Box(touch - kGap_m, 0.3, M_PI / 4, 1.0, 1.0)), 0.0);
}

TEST(Overlaps, CornerAgainstARotatedFaceNeedsTheOtherBoxsAxes) {
  // A's corner (1, 1) faces B's edge: B is rotated 45 deg with a face normal along
  // n = (1, 1) / sqrt(2), centred at (1, 1) + n (half_length + gap), so its back face passes
  // `gap` from the corner. Projected on A's own axes the boxes overlap even for gap 0.25
  // (B's centre x = 1 + 1.25 / sqrt(2) = 1.884 < 1 + B's radius (1 + 0.4) / sqrt(2) = 1.990),
  // so only B's axes separate them.
  const Footprint a = Box(0, 0, 0, 1.0, 1.0);
  const Eigen::Vector2d n = Eigen::Vector2d(1, 1).normalized();
  const auto b_at = [&](double gap) {
    const Eigen::Vector2d c = Eigen::Vector2d(1, 1) + n * (1.0 + gap);
    return Box(c.x(), c.y(), M_PI / 4, 1.0, 0.4);
  };
  EXPECT_FALSE(Overlaps(a, b_at(kGap_m)));
  EXPECT_TRUE(Overlaps(a, b_at(-kGap_m)));
  EXPECT_NEAR(Distance(a, b_at(kGap_m)), kGap_m, kDistanceTolerance_m);
  EXPECT_NEAR(Distance(a, b_at(0.25)), 0.25, kDistanceTolerance_m);
  EXPECT_NEAR(Distance(b_at(0.25), a), 0.25, kDistanceTolerance_m);  // symmetric
}

TEST(Distance, DiagonallyOffsetBoxesAreCornerToCornerApart) {
  // A: half (1, 0.5) at the origin, B: half (0.5, 0.25) at (3, 2). Gaps along x and y:
  // 3 - 1 - 0.5 = 1.5 and 2 - 0.5 - 0.25 = 1.25, closest points the corners (1, 0.5) and
  // (2.5, 1.75): distance hypot(1.5, 1.25) = 1.952562.
  const Footprint a = Box(0, 0, 0, 1.0, 0.5);
  const Footprint b = Box(3, 2, 0, 0.5, 0.25);
  EXPECT_FALSE(Overlaps(a, b));
  EXPECT_NEAR(Distance(a, b), std::hypot(1.5, 1.25), kDistanceTolerance_m);
  EXPECT_NEAR(Distance(b, a), std::hypot(1.5, 1.25), kDistanceTolerance_m);
}

TEST(Distance, RotatedPairMatchesAClosedForm) {
  // Both boxes rotated by 30 deg about the origin: distances are rotation invariant, so the
  // axis-aligned pair above rotated as a whole keeps hypot(1.5, 1.25).
  const double r = M_PI / 6;
  const Eigen::Vector2d cb = Eigen::Rotation2Dd(r) * Eigen::Vector2d(3, 2);
  const Footprint a = Box(0, 0, r, 1.0, 0.5);
  const Footprint b = Box(cb.x(), cb.y(), r, 0.5, 0.25);
  EXPECT_NEAR(Distance(a, b), std::hypot(1.5, 1.25), kDistanceTolerance_m);
}

TEST(Distance, TwoLimosSideBySideAreTheLateralGapApart) {
  // Same heading, rear axles 0.25 m apart sideways: 0.25 - 0.22 = 0.03 m between the bodies.
  const VehicleParams p;
  VehicleState left;
  left.yaw = 0.7;
  VehicleState right = left;
  left.x = -0.25 * std::sin(0.7);
  left.y = 0.25 * std::cos(0.7);
  EXPECT_FALSE(Overlaps(FootprintOf(left, p), FootprintOf(right, p)));
  EXPECT_NEAR(Distance(FootprintOf(left, p), FootprintOf(right, p)), 0.03, kDistanceTolerance_m);
  // Inflating one by 2 cm leaves 1 cm; by 4 cm they overlap.
  EXPECT_NEAR(Distance(FootprintOf(left, p).Inflated(0.02), FootprintOf(right, p)), 0.01,
              kDistanceTolerance_m);
  EXPECT_TRUE(Overlaps(FootprintOf(left, p).Inflated(0.04), FootprintOf(right, p)));
}

TEST(Distance, PointToRectangleIsZeroInsideAndEuclideanOutside) {
  const Footprint f = Box(1, 1, M_PI / 2, 1.0, 0.5);  // long axis along world y
  EXPECT_TRUE(f.Contains({1.4, 1.9}));
  EXPECT_FALSE(f.Contains({1.6, 1.0}));
  EXPECT_EQ(Distance(f, Eigen::Vector2d(1.2, 1.5)), 0.0);
  // World x spans [0.5, 1.5], y spans [0, 2]: (2.5, 1) is 1.0 off the side, (2.5, 3) is
  // hypot(1, 1) off the corner (1.5, 2).
  EXPECT_NEAR(Distance(f, Eigen::Vector2d(2.5, 1.0)), 1.0, kDistanceTolerance_m);
  EXPECT_NEAR(Distance(f, Eigen::Vector2d(2.5, 3.0)), std::sqrt(2.0), kDistanceTolerance_m);
}

TEST(Footprint, InflatedByNegativeMarginShrinksToZeroAtMost) {
  const Footprint f = Box(0, 0, 0, 0.2, 0.1).Inflated(-0.15);
  EXPECT_NEAR(f.half_length, 0.05, 1e-15);
  EXPECT_EQ(f.half_width, 0.0);
}

}  // namespace
}  // namespace svr::vehicle
