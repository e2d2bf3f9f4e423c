// Route geometry (connectors, junction commands, stop lines, invalid routes) and RouteProgress
// (progress, corridor exits, missed turns), on the shipped worlds.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "svr/scenario/route.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace svr::scenario {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

const world::World& Mocam() {
  static const world::World world = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  return world;
}
const world::World& Agx() {
  static const world::World world = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/agx_indoor.yaml");
  return world;
}

// The route of deploy/scenarios/turns.yaml.
Route TurnRoute() {
  return Route(Mocam(), {{"main_ew", 1}, {"west_ns", 1}, {"ring", 0}}, {{"main_ew", 1}, 1.4});
}

std::string InvalidArgumentOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}

TEST(Route, ConnectorsAreContinuousTangentAndNoTighterThanTheMinimumRadius) {
  const Route route = TurnRoute();
  const auto& points = route.path().points();
  // No gaps: LanePath already rejects tiny segments; nothing is longer than a lane segment.
  double max_turn = 0;
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    const Eigen::Vector2d a = points[i] - points[i - 1];
    const Eigen::Vector2d b = points[i + 1] - points[i];
    max_turn = std::max(max_turn, std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))));
  }
  // The ring's corners are 15 deg polygons; connectors and lane joins turn much less per vertex.
  EXPECT_LE(max_turn, 15.5 * kPi / 180);
  ASSERT_EQ(route.legs().size(), 3U);
  for (std::size_t k = 0; k + 1 < route.legs().size(); ++k) {
    // Connector k runs from the end of leg k to the start of leg k + 1; both ends lie on their
    // lanes' centres and head along them.
    const double s0 = route.legs()[k].s_end_m;
    const double s1 = route.legs()[k + 1].s_begin_m;
    ASSERT_LT(s0, s1);
    for (const auto& [s, lane] : {std::make_pair(s0, route.legs()[k].lane), std::make_pair(s1, route.legs()[k + 1].lane)}) {
      const world::LanePath path = world::LaneTravelPath(*Mocam().FindRoad(lane.road), lane.lane);
      EXPECT_NEAR(path.Project(route.path().PointAt(s)).lateral_m, 0, 1e-9) << lane.road;
    }
    // 1 / 0.6 m, plus the polygon's discretisation (2 cm chords) and the Bezier's departure
    // from a true circle (its curvature peaks about 5 % above the circle's).
    EXPECT_LE(route.MaxCurvature(s0 + 0.03, s1 - 0.03), 1 / 0.6 * 1.1) << "connector " << k;
  }
}

TEST(Route, TurnRouteCommandsRightThenLeftThenStraightAtTheRightPlaces) {
  const Route route = TurnRoute();
  ASSERT_GE(route.junctions().size(), 3U);
  const Junction& right = route.junctions()[0];
  const Junction& left = route.junctions()[1];
  EXPECT_EQ(right.intersection, "x_west");
  EXPECT_EQ(right.kind, HighLevelCommand::kRight);
  EXPECT_NEAR(right.heading_change_rad, -kPi / 2, 0.02);
  EXPECT_EQ(right.from_lane, 0U);
  EXPECT_EQ(right.to_lane, 1U);
  // main_ew lane 1 runs from x = -7; x_west's square starts at x = -3.4, so the route enters
  // it at s = 3.6 m. The natural connector (0.675 m quarter circle) starts right there.
  EXPECT_NEAR(right.s_enter_m, 3.6, 1e-6);
  EXPECT_NEAR(right.s_begin_m, 3.6, 1e-6);
  EXPECT_EQ(left.intersection, "t_southwest");
  EXPECT_EQ(left.kind, HighLevelCommand::kLeft);
  EXPECT_NEAR(left.heading_change_rad, kPi / 2, 0.02);
  EXPECT_EQ(route.junctions()[2].intersection, "t_southeast");
  EXPECT_EQ(route.junctions()[2].kind, HighLevelCommand::kStraight);

  constexpr double kAnnounce = 1.5;
  constexpr double kEps = 1e-3;
  EXPECT_EQ(route.CommandAt(right.s_begin_m - kAnnounce - kEps, kAnnounce), HighLevelCommand::kFollowLane);
  EXPECT_EQ(route.CommandAt(right.s_begin_m - kAnnounce + kEps, kAnnounce), HighLevelCommand::kRight);
  EXPECT_EQ(route.CommandAt(right.s_end_m - kEps, kAnnounce), HighLevelCommand::kRight);
  EXPECT_EQ(route.CommandAt(right.s_end_m + kEps, kAnnounce), HighLevelCommand::kFollowLane);
  EXPECT_EQ(route.CommandAt(left.s_begin_m - kAnnounce + kEps, kAnnounce), HighLevelCommand::kLeft);
  EXPECT_EQ(route.CommandAt(left.s_end_m + kEps, kAnnounce), HighLevelCommand::kFollowLane);
  EXPECT_EQ(route.NextJunction(0)->intersection, "x_west");
  EXPECT_EQ(route.NextJunction(right.s_end_m + kEps)->intersection, "t_southwest");
  // The route crosses stop_w_eb (main_ew s = 3.5, lanes 0 and 1), governed by light_w_eb.
  ASSERT_FALSE(route.stops().empty());
  EXPECT_EQ(route.stops()[0].stop_line, "stop_w_eb");
  EXPECT_EQ(route.stops()[0].traffic_light, "light_w_eb");
  EXPECT_NEAR(route.stops()[0].s_m, 3.5, 1e-9);
}

TEST(Route, LeftTurnAtASignalisedIntersectionAndStraightPasses) {
  const Route left(Mocam(), {{"main_ew", 0}, {"east_ns", 0}}, {{"main_ew", 0}, 1.4});
  // x_west straight, x_east left; east_ns ends inside t_northeast, where the route ends.
  ASSERT_EQ(left.junctions().size(), 2U);
  EXPECT_EQ(left.junctions()[0].intersection, "x_west");
  EXPECT_EQ(left.junctions()[0].kind, HighLevelCommand::kStraight);
  EXPECT_EQ(left.junctions()[1].intersection, "x_east");
  EXPECT_EQ(left.junctions()[1].kind, HighLevelCommand::kLeft);

  // One lane: the avenue's eastbound lane 0 passes x_west and x_east straight; it ends inside
  // t_east, which is not a junction of the route (the route ends there).
  const Route straight(Mocam(), {{"main_ew", 0}}, {{"main_ew", 0}, 1.4});
  ASSERT_EQ(straight.junctions().size(), 2U);
  EXPECT_EQ(straight.junctions()[0].kind, HighLevelCommand::kStraight);
  EXPECT_EQ(straight.junctions()[1].intersection, "x_east");
  ASSERT_EQ(straight.stops().size(), 2U);
  EXPECT_NEAR(straight.stops()[0].s_m, 3.5, 1e-9);
  EXPECT_NEAR(straight.stops()[1].s_m, 8.5, 1e-9);
  EXPECT_EQ(straight.stops()[1].traffic_light, "light_e_eb");
  EXPECT_DOUBLE_EQ(straight.start_s(), 1.4);
}

TEST(Route, ClosedLoopIsOneClosedPathWithItsStopLine) {
  const Route loop(Agx(), {{"loop", 0}}, {{"loop", 0}, 12.43});
  EXPECT_TRUE(loop.closed());
  EXPECT_NEAR(loop.Length(), 13.633, 1e-3);
  EXPECT_NEAR(loop.start_s(), 12.43, 1e-9);
  EXPECT_TRUE(loop.junctions().empty());
  EXPECT_EQ(loop.CommandAt(5.0, 1.5), HighLevelCommand::kFollowLane);
  ASSERT_EQ(loop.stops().size(), 1U);
  EXPECT_EQ(loop.stops()[0].stop_line, "stop_east");
  EXPECT_EQ(loop.stops()[0].traffic_light, "light_east");
  EXPECT_NEAR(loop.stops()[0].s_m, 1.2, 1e-9);
  // The inner lane runs the other way: it does not cross stop_east (lane 0 only).
  EXPECT_TRUE(Route(Agx(), {{"loop", 1}}, {{"loop", 1}, 0}).stops().empty());
  // Ahead wraps on a closed route.
  EXPECT_NEAR(loop.Ahead(12.43, 1.2), 1.2 + 13.633 - 12.43, 1e-3);
}

TEST(Route, RejectsUnconnectedAndMalformedRoutesNamingTheLanes) {
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"west_ns", 0}, {"east_ns", 0}}, {{"west_ns", 0}, 1.0}); }),
              HasSubstr("route lane 0 (west_ns lane 0) -> lane 1 (east_ns lane 0): not connected through an "
                        "intersection"));
  // x_west is behind an ego that starts east of it.
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"main_ew", 0}, {"west_ns", 0}}, {{"main_ew", 0}, 6.0}); }),
              HasSubstr("route lane 0 (main_ew lane 0) -> lane 1 (west_ns lane 0): not connected"));
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"main_ew", 0}, {"main_ew", 1}}, {{"main_ew", 0}, 1.0}); }),
              HasSubstr("consecutive lanes on the same road"));
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"main_ew", 1}}, {{"main_ew", 0}, 1.0}); }),
              HasSubstr("route: lane 0 (main_ew lane 1) is not the start lane (main_ew lane 0)"));
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"main_ew", 0}, {"boulevard", 0}}, {{"main_ew", 0}, 1.0}); }),
              HasSubstr("route lane 1: no road 'boulevard' in world 'mocam_city'"));
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {{"main_ew", 7}}, {{"main_ew", 7}, 1.0}); }),
              HasSubstr("road 'main_ew' has lanes 0..3, not lane 7"));
  EXPECT_THAT(InvalidArgumentOf([] { Route(Mocam(), {}, {{"main_ew", 0}, 1.0}); }), HasSubstr("route: no lanes"));
  RouteConfig bad;
  bad.min_turn_radius_m = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { Route(Mocam(), {{"main_ew", 0}}, {{"main_ew", 0}, 1.0}, bad); }),
              HasSubstr("RouteConfig.min_turn_radius_m must be > 0, got 0"));
}

// Feeds the tracker poses along a polyline every 1 cm.
void Drive(RouteProgress& progress, const std::vector<Eigen::Vector2d>& polyline, double& t) {
  for (std::size_t i = 0; i + 1 < polyline.size(); ++i) {
    const Eigen::Vector2d d = polyline[i + 1] - polyline[i];
    const int steps = static_cast<int>(std::ceil(d.norm() / 0.01));
    for (int k = 0; k < steps; ++k) {
      t += 0.02;
      progress.Update(t, polyline[i] + d * (static_cast<double>(k) / steps), std::atan2(d.y(), d.x()));
    }
  }
}

TEST(RouteProgress, FollowingThePathProgressesItsLengthWithoutMissedTurns) {
  const Route route = TurnRoute();
  RouteProgress progress(Mocam(), route);
  double t = 0;
  std::vector<Eigen::Vector2d> along;
  for (double s = route.start_s(); s <= route.Length(); s += 0.05) along.push_back(route.path().PointAt(s));
  Drive(progress, along, t);
  EXPECT_NEAR(progress.progress_m(), along.size() * 0.05 - 0.05, 0.02);
  EXPECT_TRUE(progress.missed_turns().empty());
  EXPECT_EQ(progress.corridor_exits(), 0);
  EXPECT_EQ(progress.junctions_passed(), route.junctions().size());
  EXPECT_TRUE(progress.reached_end());
}

TEST(RouteProgress, GoingStraightInsteadOfTurningRightIsAMissedTurn) {
  RouteProgress progress(Mocam(), TurnRoute());
  double t = 0;
  // Straight on along main_ew lane 1 (y = -0.225) through x_west instead of turning right.
  Drive(progress, {{-5.6, -0.225}, {0.0, -0.225}}, t);
  ASSERT_EQ(progress.missed_turns().size(), 1U);
  const MissedTurn& missed = progress.missed_turns()[0];
  EXPECT_EQ(missed.junction, "x_west");
  EXPECT_EQ(missed.expected.road, "west_ns");
  EXPECT_EQ(missed.expected.lane, 1);
  EXPECT_EQ(missed.actual_road, "main_ew");
  EXPECT_EQ(missed.actual_lane, 1);
  EXPECT_NEAR(missed.time_s, (-1.6 + 5.6) / 0.01 * 0.02, 0.1);  // when it left the square at x = -1.6
  EXPECT_EQ(progress.corridor_exits(), 1);  // and it left the route's corridor once
  EXPECT_TRUE(progress.off_route());
  // Progress stops where the ego left the corridor: about the start of the turn plus a bit.
  EXPECT_LT(progress.progress_m(), 3.6 - 1.4 + 1.0);
}

// An evaluation's put-back after a missed turn: carried through the junction, the ego is
// tracked again from there and what it drives next counts, the jump does not.
TEST(RouteProgress, RelocatedPastAMissedJunctionTrackingAndProgressGoOn) {
  const Route route = TurnRoute();
  RouteProgress progress(Mocam(), route);
  double t = 0;
  Drive(progress, {{-5.6, -0.225}, {0.0, -0.225}}, t);  // straight on: x_west missed
  ASSERT_EQ(progress.missed_turns().size(), 1U);
  const double before = progress.progress_m();
  // Beyond Update's 2 m search window ahead of where the tracker is, and past the junction.
  const double put_at = std::max(progress.s() + 2.5, route.junctions().front().s_end_m + 0.2);
  ASSERT_LT(put_at + 1.0, route.Length());
  progress.Relocate(put_at);
  std::vector<Eigen::Vector2d> along;
  for (double s = put_at; s <= put_at + 1.0; s += 0.05) along.push_back(route.path().PointAt(s));
  Drive(progress, along, t);
  EXPECT_FALSE(progress.off_route());
  EXPECT_NEAR(progress.s(), put_at + 1.0, 0.06);
  // 1 m more driven; the jump from where it left the corridor to put_at is not progress.
  EXPECT_NEAR(progress.progress_m(), before + 1.0, 0.1);
  EXPECT_EQ(progress.missed_turns().size(), 1U);  // the missed junction is not judged again

  EXPECT_THROW(progress.Relocate(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(RouteProgress, TurningTheWrongWayIsAMissedTurnOnTheOtherRoad) {
  RouteProgress progress(Mocam(), TurnRoute());
  double t = 0;
  // Left into west_ns lane 0 (northbound, x = -2.275) instead of right.
  std::vector<Eigen::Vector2d> path{{-5.6, -0.225}, {-3.4, -0.225}};
  for (int k = 1; k <= 20; ++k) {
    const double a = k * kPi / 40;  // quarter circle of radius 1.125 about (-3.4, 0.9)
    path.emplace_back(-3.4 + 1.125 * std::sin(a), 0.9 - 1.125 * std::cos(a));
  }
  path.emplace_back(-2.275, 3.0);
  Drive(progress, path, t);
  ASSERT_EQ(progress.missed_turns().size(), 1U);
  EXPECT_EQ(progress.missed_turns()[0].actual_road, "west_ns");
  EXPECT_EQ(progress.missed_turns()[0].actual_lane, 0);
}

TEST(RouteProgress, ClosedRouteProgressKeepsGrowingLapAfterLap) {
  const Route loop(Agx(), {{"loop", 0}}, {{"loop", 0}, 0.0});
  RouteProgress progress(Agx(), loop);
  double t = 0;
  std::vector<Eigen::Vector2d> laps;
  for (double s = 0; s <= 2.5 * loop.Length(); s += 0.05) laps.push_back(loop.path().PointAt(s));
  Drive(progress, laps, t);
  EXPECT_NEAR(progress.progress_m(), 2.5 * loop.Length(), 0.06);
  EXPECT_EQ(progress.corridor_exits(), 0);
}

}  // namespace
}  // namespace svr::scenario
