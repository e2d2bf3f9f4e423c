#include "svr/world/road_geometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "svr/world/world_loader.h"

namespace svr::world {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// Arithmetic on metre-scale coordinates (sums of a few dozen products) stays within this.
constexpr double kRoundingTolerance = 1e-9;

Road StraightRoad(int lanes = 2, double lane_width_m = 0.45) {
  Road road;
  road.id = "straight";
  road.centerline = {{0, 0}, {4, 0}, {10, 0}};
  road.lanes = lanes;
  road.lane_width_m = lane_width_m;
  return road;
}

// A regular polygon of n vertices on a circle of radius r, counter-clockwise.
Road PolygonLoop(int n, double r) {
  Road road;
  road.id = "loop";
  road.closed = true;
  for (int i = 0; i < n; ++i) {
    const double angle = 2 * kPi * i / n;
    road.centerline.emplace_back(r * std::cos(angle), r * std::sin(angle));
  }
  return road;
}

// True if segments [a, b] and [c, d] cross (proper intersection, shared ends excluded).
bool SegmentsCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double d1 = cross(b - a, c - a);
  const double d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c);
  const double d4 = cross(d - c, b - c);
  return d1 * d2 < 0 && d3 * d4 < 0;
}

bool SelfIntersects(const LanePath& path) {
  const std::vector<Eigen::Vector2d>& p = path.points();
  const std::size_t n = p.size();
  const std::size_t segments = path.closed() ? n : n - 1;
  for (std::size_t i = 0; i < segments; ++i) {
    for (std::size_t j = i + 2; j < segments; ++j) {
      if (path.closed() && i == 0 && j == segments - 1) {
        continue;  // neighbours through the closing vertex
      }
      if (SegmentsCross(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) {
        return true;
      }
    }
  }
  return false;
}

TEST(LaneCenterline, StraightRoadLanesLieAtExactOffsets) {
  const Road road = StraightRoad();
  // Two lanes of 0.45 m: lane 0 at (0 + 0.5 - 1) * 0.45 = -0.225 (right), lane 1 at +0.225.
  EXPECT_DOUBLE_EQ(LaneOffset(road, 0), -0.225);
  EXPECT_DOUBLE_EQ(LaneOffset(road, 1), 0.225);
  const LanePath right = LaneCenterline(road, 0);
  const LanePath left = LaneCenterline(road, 1);
  for (const double s : {0.0, 2.0, 4.0, 7.5, 10.0}) {
    EXPECT_NEAR(right.PointAt(s).x(), s, kRoundingTolerance);
    EXPECT_NEAR(right.PointAt(s).y(), -0.225, kRoundingTolerance);
    EXPECT_NEAR(left.PointAt(s).y(), 0.225, kRoundingTolerance);
  }
  EXPECT_NEAR(right.Length(), 10, kRoundingTolerance);
}

TEST(LaneCenterline, ThreeLanesCentreTheMiddleOneOnTheCenterline) {
  const Road road = StraightRoad(3, 0.5);
  EXPECT_DOUBLE_EQ(LaneOffset(road, 0), -0.5);
  EXPECT_DOUBLE_EQ(LaneOffset(road, 1), 0.0);
  EXPECT_DOUBLE_EQ(LaneOffset(road, 2), 0.5);
  EXPECT_DOUBLE_EQ(LaneBoundaryOffset(road, 0), -0.75);
  EXPECT_DOUBLE_EQ(LaneBoundaryOffset(road, 3), 0.75);
  EXPECT_DOUBLE_EQ(RoadWidth(road), 1.5);
}

TEST(LaneCenterline, RejectsALaneOutOfRange) {
  const Road road = StraightRoad();
  try {
    (void)LaneCenterline(road, 2);
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "road 'straight' has lanes 0..1, not lane 2");
  }
  EXPECT_THROW((void)LaneOffset(road, -1), std::out_of_range);
}

TEST(LaneCenterline, PolygonLoopLaneLengthsMatchTheClosedForm) {
  // A regular n-gon with circumradius r has apothem a = r cos(pi/n); its mitred offset by d
  // (positive = left = inwards for a counter-clockwise loop) is the n-gon with apothem a - d,
  // perimeter 2 n (a - d) tan(pi/n).
  const int n = 144;
  const double r = 2.0;
  const Road road = PolygonLoop(n, r);
  const double apothem = r * std::cos(kPi / n);
  for (int lane = 0; lane < 2; ++lane) {
    const double d = LaneOffset(road, lane);
    const double exact = 2 * n * (apothem - d) * std::tan(kPi / n);
    EXPECT_NEAR(LaneCenterline(road, lane).Length(), exact, kRoundingTolerance) << lane;
    // and about 2 pi (r - d): lane 0 (outer) longer, lane 1 (inner) shorter. To second order
    // in x = pi/n the polygon differs from that circle by 2 pi x^2 |(r - d)/3 - r/2|:
    // 0.9 mm for the outer lane, 1.2 mm for the inner one.
    EXPECT_NEAR(LaneCenterline(road, lane).Length(), 2 * kPi * (r - d), 1.5e-3) << lane;
  }
  EXPECT_NEAR(RoadLength(road), 2 * n * r * std::sin(kPi / n), kRoundingTolerance);
}

TEST(LaneCenterline, MiterJoinKeepsBothSidesOfACornerAtTheOffset) {
  Road road;
  road.id = "corner";
  road.centerline = {{0, 0}, {2, 0}, {2, 2}};      // a left turn of 90 deg
  const LanePath right = LaneCenterline(road, 0);  // outside of the turn, 0.225 m
  // The offset corner is at (2 + d, -d): distance d from both segments' lines.
  EXPECT_NEAR(right.points()[1].x(), 2.225, kRoundingTolerance);
  EXPECT_NEAR(right.points()[1].y(), -0.225, kRoundingTolerance);
  EXPECT_NEAR(right.Length(), 2 * 2.225, kRoundingTolerance);
  const LanePath left = LaneCenterline(road, 1);  // inside
  EXPECT_NEAR(left.points()[1].x(), 1.775, kRoundingTolerance);
  EXPECT_NEAR(left.points()[1].y(), 0.225, kRoundingTolerance);
  EXPECT_NEAR(left.Length(), 2 * 1.775, kRoundingTolerance);
}

TEST(LaneCenterline, ShippedTracksLanesAndEdgesDoNotSelfIntersect) {
  const std::string dir = std::string(SVR_SOURCE_DIR) + "/deploy/worlds/";
  for (const char* file : {"agx_indoor.yaml", "mocam_city.yaml"}) {
    const World world = LoadWorld(dir + file);
    for (const Road& road : world.roads) {
      for (int lane = 0; lane < road.lanes; ++lane) {
        EXPECT_FALSE(SelfIntersects(LaneCenterline(road, lane))) << file << " " << road.id;
      }
      for (int boundary = 0; boundary <= road.lanes; ++boundary) {
        EXPECT_FALSE(SelfIntersects(RoadOffsetPath(road, LaneBoundaryOffset(road, boundary))))
            << file << " " << road.id << " boundary " << boundary;
      }
    }
  }
}

TEST(LaneTravelPath, LeftLaneRunsAgainstTheCenterline) {
  const Road road = StraightRoad();
  EXPECT_FALSE(LaneRunsAgainstCenterline(road, 0));
  EXPECT_TRUE(LaneRunsAgainstCenterline(road, 1));
  const LanePath lane1 = LaneTravelPath(road, 1);
  EXPECT_NEAR(lane1.PointAt(0).x(), 10, kRoundingTolerance);
  EXPECT_NEAR(lane1.HeadingAt(1), kPi, kRoundingTolerance);
  EXPECT_NEAR(LaneTravelPath(road, 0).HeadingAt(1), 0, kRoundingTolerance);
}

TEST(LaneTravelPath, ReversedLoopKeepsItsStartAndLength) {
  const Road road = PolygonLoop(36, 1.5);
  const LanePath along = LaneCenterline(road, 1);
  const LanePath travel = LaneTravelPath(road, 1);
  EXPECT_NEAR((travel.PointAt(0) - along.PointAt(0)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR(travel.Length(), along.Length(), kRoundingTolerance);
  // Going the other way: a small step along travel is a step back along the loop.
  EXPECT_NEAR((travel.PointAt(0.01) - along.PointAt(along.Length() - 0.01)).norm(), 0,
              kRoundingTolerance);
}

TEST(LanePath, ProjectInvertsPointAt) {
  const Road road = PolygonLoop(24, 1.2);
  const LanePath path = LaneCenterline(road, 0);
  for (double s = 0; s < path.Length(); s += 0.37) {
    const PathProjection on = path.Project(path.PointAt(s));
    EXPECT_NEAR(on.s_m, s, kRoundingTolerance);
    EXPECT_NEAR(on.lateral_m, 0, kRoundingTolerance);
  }
}

TEST(LanePath, ProjectGivesSignedLateralOffset) {
  const LanePath path({{0, 0}, {10, 0}}, false);
  const PathProjection left = path.Project({3, 0.4});
  EXPECT_NEAR(left.s_m, 3, kRoundingTolerance);
  EXPECT_NEAR(left.lateral_m, 0.4, kRoundingTolerance);
  EXPECT_NEAR(path.Project({7, -0.25}).lateral_m, -0.25, kRoundingTolerance);
  // A road's lane centre projects onto the road centreline at the lane's offset.
  const Road road = StraightRoad();
  const LanePath centerline = RoadCenterline(road);
  EXPECT_NEAR(centerline.Project(LaneCenterline(road, 0).PointAt(5)).lateral_m, -0.225,
              kRoundingTolerance);
}

TEST(LanePath, PointAtWrapsOnClosedPathsAndClampsOnOpenOnes) {
  const LanePath square({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, true);
  EXPECT_NEAR(square.Length(), 4, kRoundingTolerance);  // the closing segment counts
  EXPECT_NEAR((square.PointAt(4.5) - Eigen::Vector2d(0.5, 0)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR((square.PointAt(-0.5) - Eigen::Vector2d(0, 0.5)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR(square.HeadingAt(3.5), -kPi / 2, kRoundingTolerance);  // closing segment, -y
  const LanePath open({{0, 0}, {1, 0}}, false);
  EXPECT_NEAR((open.PointAt(5) - Eigen::Vector2d(1, 0)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR((open.PointAt(-5) - Eigen::Vector2d(0, 0)).norm(), 0, kRoundingTolerance);
}

TEST(LanePath, HeadingIsThatOfTheSegmentStartingAtAVertex) {
  const LanePath path({{0, 0}, {1, 0}, {1, 1}}, false);
  EXPECT_NEAR(path.HeadingAt(0.5), 0, kRoundingTolerance);
  EXPECT_NEAR(path.HeadingAt(1.0), kPi / 2, kRoundingTolerance);
  EXPECT_NEAR(path.HeadingAt(2.0), kPi / 2, kRoundingTolerance);  // the end: last segment
}

TEST(LanePath, RejectsInvalidPolylinesSayingWhy) {
  const auto message = [](std::vector<Eigen::Vector2d> points, bool closed) {
    try {
      LanePath path(std::move(points), closed);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message({{0, 0}}, false), "has 1 point; an open polyline needs at least 2");
  EXPECT_EQ(message({{0, 0}, {1, 0}, {1, 0.0005}}, false),
            "segment 1 (point 1 to point 2) is 0.0005 m long, shorter than the minimum 0.001 m");
  EXPECT_EQ(message({{0, 0}, {1, 0}, {0, 0.1}}, false),
            "turns by 174 deg at point 1, more than the 150 deg a polyline may turn at a vertex");
  EXPECT_EQ(message({{0, 0}, {std::nan(""), 0}}, false), "point 1 is not finite");
}

TEST(OffsetPolyline, RejectsAnOffsetThatFoldsBack) {
  // A 1 m square, offset 0.6 m inwards: the inner square would have side -0.2 m.
  try {
    (void)OffsetPolyline({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, true, 0.6);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("the offset by 0.6 m to the left folds back at segment 0"));
  }
  // Outwards is fine at any distance.
  EXPECT_NO_THROW((void)OffsetPolyline({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, true, -0.6));
}

TEST(StopLineGeometry, SpansTheListedLanesAcrossTheRoad) {
  const Road road = StraightRoad();
  StopLine stop_line;
  stop_line.id = "s";
  stop_line.road = road.id;
  stop_line.s_m = 6;
  stop_line.lanes = {0};
  const StopLineSegment lane0 = StopLineGeometry(road, stop_line);
  EXPECT_NEAR((lane0.right_W - Eigen::Vector2d(6, -0.45)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR((lane0.left_W - Eigen::Vector2d(6, 0)).norm(), 0, kRoundingTolerance);
  EXPECT_NEAR(lane0.road_heading, 0, kRoundingTolerance);
  stop_line.lanes.clear();  // all lanes
  const StopLineSegment all = StopLineGeometry(road, stop_line);
  EXPECT_NEAR((all.left_W - Eigen::Vector2d(6, 0.45)).norm(), 0, kRoundingTolerance);
  stop_line.road = "other";
  EXPECT_THROW((void)StopLineGeometry(road, stop_line), std::invalid_argument);
}

}  // namespace
}  // namespace svr::world
