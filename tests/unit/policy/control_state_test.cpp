// What a control tick of the policy node does (ControlState): skip or hold without a fresh
// pose or, for a privileged driver, before the first obstacle list; drive with the input
// otherwise. Route progress within its window and the planner's report; one command per
// instant; the first-command rule.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "svr/policy/control_state.h"
#include "svr/world/world_loader.h"

namespace svr::policy {
namespace {

const world::World& Mocam() {
  static const world::World world = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  return world;
}

// main_ew lane 1 from s = 1.4, right at x_west, left at t_southwest, straight at t_southeast
// (route_test.cpp's TurnRoute).
scenario::Route TurnRoute() {
  return scenario::Route(Mocam(), {{"main_ew", 1}, {"west_ns", 1}, {"ring", 0}}, {{"main_ew", 1}, 1.4});
}

constexpr double kAnnounceM = 1.5;
constexpr std::int64_t kNow = 10'000'000'000;

// The ego on the route's path at arc length s, heading along it.
EgoState EgoAt(const scenario::Route& route, double s, std::int64_t stamp_ns, double speed = 0.4) {
  const Eigen::Vector2d p = route.path().PointAt(s);
  EgoState ego;
  ego.stamp_ns = stamp_ns;
  ego.pose = {p.x(), p.y(), 0.0};
  ego.speed_mps = speed;
  return ego;
}

ControlState MakeState(bool privileged, bool hold_without_pose) {
  return ControlState(TurnRoute(), ControlStateConfig{kAnnounceM, hold_without_pose, privileged});
}

TEST(HoldDecision, BrakesFullyAndSaysWhy) {
  const DriveDecision hold = HoldDecision();
  EXPECT_DOUBLE_EQ(hold.actuators.brake, 1);
  EXPECT_DOUBLE_EQ(hold.actuators.throttle, 0);
  EXPECT_DOUBLE_EQ(hold.actuators.steer, 0);
  EXPECT_EQ(hold.command, HighLevelCommand::kFollowLane);
  EXPECT_EQ(hold.reason, "no ego pose yet: standing");
}

TEST(ControlStateTick, WithoutAPoseSkipsOrHoldsAsConfigured) {
  ControlState skipping = MakeState(false, false);
  EXPECT_EQ(skipping.Tick(kNow).action, TickAction::kSkip);
  ControlState holding = MakeState(false, true);
  EXPECT_EQ(holding.Tick(kNow).action, TickAction::kHold);
  EXPECT_FALSE(holding.progress().valid());  // a hold does not move the route progress
}

TEST(ControlStateTick, DrivesOnAPoseUpToMaxPoseAgeOldAndNotOnAnOlderOne) {
  const scenario::Route route = TurnRoute();
  ControlState state = MakeState(false, false);
  state.SetEgo(EgoAt(route, route.start_s(), kNow - kMaxPoseAgeNs));
  EXPECT_EQ(state.Tick(kNow).action, TickAction::kDrive);
  EXPECT_EQ(state.Tick(kNow + 1).action, TickAction::kSkip);  // now 1 ns beyond the age limit
  ControlState holding = MakeState(false, true);
  holding.SetEgo(EgoAt(route, route.start_s(), kNow - kMaxPoseAgeNs - 1));
  EXPECT_EQ(holding.Tick(kNow).action, TickAction::kHold);
}

TEST(ControlStateTick, APrivilegedDriverWaitsForTheFirstObstacleList) {
  const scenario::Route route = TurnRoute();
  ControlState state = MakeState(true, false);
  state.SetEgo(EgoAt(route, route.start_s(), kNow));
  EXPECT_EQ(state.Tick(kNow).action, TickAction::kSkip);
  state.SetObstacles({});  // an empty list still says the world was looked at
  EXPECT_EQ(state.Tick(kNow).action, TickAction::kDrive);
}

TEST(ControlStateTick, TheInputCarriesTimeSinceTheFirstDrivenTickEgoCommandObstaclesAndLights) {
  const scenario::Route route = TurnRoute();
  ControlState state = MakeState(true, false);
  Obstacle cutter;
  cutter.id = "cutter";
  state.SetObstacles({cutter});
  state.SetLight("light_w_eb", world::LightState::kGreen);
  state.SetEgo(EgoAt(route, route.start_s(), kNow, 0.4));
  EXPECT_DOUBLE_EQ(state.Tick(kNow).input.time_s, 0);
  const ControlTick later = state.Tick(kNow + 50'000'000);
  ASSERT_EQ(later.action, TickAction::kDrive);
  EXPECT_DOUBLE_EQ(later.input.time_s, 0.05);
  EXPECT_DOUBLE_EQ(later.input.ego_speed_mps, 0.4);
  EXPECT_DOUBLE_EQ(later.input.ego_pose.x, route.path().PointAt(route.start_s()).x());
  EXPECT_EQ(later.input.command, HighLevelCommand::kFollowLane);  // 2.2 m before x_west, beyond 1.5 m
  ASSERT_EQ(later.input.obstacles.size(), 1U);
  EXPECT_EQ(later.input.obstacles[0].id, "cutter");
  EXPECT_EQ(later.input.lights.at("light_w_eb"), world::LightState::kGreen);
}

TEST(ControlStateTick, TheInputCarriesTheNewestCameraImageAndTheTickTime) {
  const scenario::Route route = TurnRoute();
  ControlState state = MakeState(false, false);
  state.SetEgo(EgoAt(route, route.start_s(), kNow));
  EXPECT_FALSE(state.Tick(kNow).input.camera.has_value());  // none before the first image
  const cv::Mat first(240, 320, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat second(240, 320, CV_8UC3, cv::Scalar(4, 5, 6));
  state.SetCamera({first, kNow - 30'000'000});
  state.SetCamera({second, kNow - 10'000'000});
  const ControlTick tick = state.Tick(kNow + 1);
  ASSERT_EQ(tick.action, TickAction::kDrive);
  EXPECT_EQ(tick.input.now_ns, kNow + 1);
  ASSERT_TRUE(tick.input.camera.has_value());
  EXPECT_EQ(tick.input.camera->stamp_ns, kNow - 10'000'000);
  EXPECT_EQ(tick.input.camera->rgb.data, second.data);  // shared, not copied
}

TEST(RouteProgress, HasNoReportBeforeTheFirstUpdate) {
  const RouteProgress progress(TurnRoute(), kAnnounceM);
  EXPECT_FALSE(progress.valid());
  EXPECT_FALSE(progress.Report().has_value());
  EXPECT_EQ(progress.command(), HighLevelCommand::kFollowLane);
}

TEST(RouteProgress, ReportsTheAnnouncedTurnItsJunctionAndTheDistanceToIt) {
  const scenario::Route route = TurnRoute();
  const scenario::Junction& right = route.junctions()[0];  // x_west, entered at s = 3.6 m
  RouteProgress progress(route, kAnnounceM);
  progress.Update(route.path().PointAt(route.start_s()));
  std::optional<RouteReport> report = progress.Report();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->command, HighLevelCommand::kFollowLane);
  EXPECT_EQ(report->junction, "");  // following the lane: no junction named
  EXPECT_NEAR(report->progress_m, 0, 1e-6);
  EXPECT_DOUBLE_EQ(report->length_m, route.Length());
  // 1 m before the square: within the 1.5 m announcement, and 1.2 m ahead of the last s.
  const double s = right.s_enter_m - 1.0;
  progress.Update(route.path().PointAt(s));
  report = progress.Report();
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->command, HighLevelCommand::kRight);
  EXPECT_EQ(report->junction, "x_west");
  EXPECT_NEAR(report->distance_to_junction_m, 1.0, 1e-6);
  EXPECT_NEAR(report->progress_m, s - route.start_s(), 1e-6);
}

TEST(RouteProgress, LooksForTheEgoOnlyWithinItsWindowAheadOfTheLastPosition) {
  const scenario::Route route = TurnRoute();
  RouteProgress progress(route, kAnnounceM);
  progress.Update(route.path().PointAt(route.start_s()));
  progress.Update(route.path().PointAt(route.start_s() + 3.0));  // beyond the 1.5 m window
  EXPECT_NEAR(progress.s(), route.start_s() + kProjectionAheadM, 1e-6);
}

TEST(CommandStamps, LetsOneCommandGoPerInstantAndOnlyForwardInTime) {
  CommandStamps stamps;
  EXPECT_TRUE(stamps.IsNew(0));
  stamps.Sent(100);
  EXPECT_FALSE(stamps.IsNew(100));
  EXPECT_FALSE(stamps.IsNew(99));
  EXPECT_TRUE(stamps.IsNew(101));
}

TEST(ShouldTryFirstCommand, OnlyBeforeTheFirstCommandAndOnceTheClockRuns) {
  EXPECT_TRUE(ShouldTryFirstCommand(0, 1));
  EXPECT_FALSE(ShouldTryFirstCommand(0, 0));  // no /clock yet
  EXPECT_FALSE(ShouldTryFirstCommand(1, kNow));
}

}  // namespace
}  // namespace svr::policy
