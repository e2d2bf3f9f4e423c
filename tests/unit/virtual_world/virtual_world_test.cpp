#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "svr/vehicle/footprint.h"
#include "svr/world/world_loader.h"
#include "virtual_world_test_support.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;
using namespace svr::virtual_world::testing;

/// A lidar point is on a box face if it is within this of the box's surface: the virtual
/// lidar is noise-free, so only float32 rounding of ~1 m ranges (~1e-7 m) separates them.
constexpr double kOnSurfaceM = 1e-3;


TEST(VirtualWorld, WaitsForTheEgoThenRunsThenFinishes) {
  VirtualWorld world(CutInConfig());
  EXPECT_EQ(world.status().phase, ScenarioPhase::kWaitingForEgo);
  EXPECT_EQ(world.Step(kT0Ns, std::nullopt).phase, ScenarioPhase::kWaitingForEgo);
  EXPECT_EQ(world.Step(kT0Ns + kTickNs, std::nullopt).phase, ScenarioPhase::kWaitingForEgo);
  EXPECT_DOUBLE_EQ(world.status().time_s, 0.0);
  // The first pose starts the scenario at that tick.
  const std::int64_t start = kT0Ns + 2 * kTickNs;
  EXPECT_EQ(world.Step(start, PoseOf(BlindEgo(world, 0), start)).phase, ScenarioPhase::kRunning);
  EXPECT_EQ(world.status().start_t_ns, start);
  EXPECT_DOUBLE_EQ(world.status().time_s, 0.0);
  // Non-increasing time is rejected with both times in the message.
  try {
    world.Step(start, std::nullopt);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not after the previous tick's " + std::to_string(start) + " ns"));
  }
  // A running tick without a pose holds the last one.
  const StepResult held = world.Step(start + kTickNs, std::nullopt);
  EXPECT_TRUE(held.held_ego_pose);
  EXPECT_NEAR(world.status().time_s, 0.02, 1e-12);
  // 20 s scenario at 1 s ticks: finished after the tick that reaches 20 s, frozen after it.
  std::int64_t t = start + kTickNs;
  for (int i = 0; i < 25 && world.status().phase == ScenarioPhase::kRunning; ++i) {
    t += 1000 * kMs;
    world.Step(t, PoseOf(BlindEgo(world, 0), t));
  }
  EXPECT_EQ(world.status().phase, ScenarioPhase::kFinished);
  const double end_time = world.status().time_s;
  EXPECT_GE(end_time, world.scenario().duration_s);
  world.Step(t + kTickNs, std::nullopt);
  EXPECT_EQ(world.status().phase, ScenarioPhase::kFinished);
  EXPECT_DOUBLE_EQ(world.status().time_s, end_time);
  EXPECT_STREQ(ToString(ScenarioPhase::kWaitingForEgo), "WAITING_FOR_EGO");
}

TEST(VirtualWorld, ObstaclesMoveAsTheScenarioRunnerSays) {
  VirtualWorld world(CutInConfig());
  scenario::ScenarioRunner reference(world.scenario(), world.twin(), world.config().ego, world.first_agent_instance());
  int ticks = 0;
  Drive(world, ticks, 1);  // starts the scenario: the reference does not step either
  for (int k = 1; k < 600; ++k) {  // 12 s: the whole cut-in
    Drive(world, ticks, 1);
    reference.Step(0.02, BlindEgo(world, k * 0.02));
    ASSERT_EQ(world.obstacles().size(), reference.agents().size());
    const Obstacle& o = world.obstacles()[0];
    const scenario::AgentState& a = reference.agents()[0];
    ASSERT_EQ(o.id, "cutter");
    EXPECT_EQ(o.instance, a.instance);
    // Same inputs, same arithmetic: equal up to the dt rounding of ns ticks (~1e-15 s).
    ASSERT_NEAR(o.X_virtual_obstacle.translation().x(), a.pose.x, 1e-9) << "tick " << k;
    ASSERT_NEAR(o.X_virtual_obstacle.translation().y(), a.pose.y, 1e-9) << "tick " << k;
    EXPECT_NEAR(o.X_virtual_obstacle.translation().z(), a.size.z() / 2, 1e-12);
    EXPECT_NEAR(o.speed_mps, a.speed_mps, 1e-9);
  }
  // The cutter ends up in the ego's lane 0 (y = -0.675), having started in lane 1.
  EXPECT_NEAR(world.obstacles()[0].X_virtual_obstacle.translation().y(), -0.675, 1e-6);
  EXPECT_EQ(world.status().fired_events.size(), reference.fired_events().size());
}

TEST(VirtualWorld, VelocityIsTheDisplacementOverTheTick) {
  VirtualWorld world(CutInConfig());
  int ticks = 0;
  Drive(world, ticks, 50);  // 1 s at 0.5 m/s, before any event
  const Obstacle& o = world.obstacles()[0];
  // Eastbound lane 1 at 0.5 m/s: v = (0.5, 0, 0).
  EXPECT_NEAR(o.velocity_virtual.x(), 0.5, 1e-9);
  EXPECT_NEAR(o.velocity_virtual.y(), 0.0, 1e-9);
  EXPECT_NEAR(o.speed_mps, 0.5, 1e-12);
}

TEST(VirtualWorld, LightsMatchTrafficLightStateAt) {
  VirtualWorld world(CutInConfig());
  int ticks = 0;
  for (int second = 0; second < 18; ++second) {
    Drive(world, ticks, 50);
    const double t = world.status().time_s;
    const auto lights = world.TrafficLights();
    ASSERT_EQ(lights.size(), world.twin().traffic_lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
      const world::TrafficLight& light = world.twin().traffic_lights[i];
      EXPECT_EQ(lights[i].id, light.id);
      EXPECT_EQ(lights[i].state, light.StateAt(t)) << light.id << " at " << t;
      // The state holds until time_to_change and differs just after it.
      ASSERT_TRUE(std::isfinite(lights[i].time_to_change_s));
      EXPECT_EQ(light.StateAt(t + lights[i].time_to_change_s - 1e-6), lights[i].state) << light.id << " at " << t;
      EXPECT_NE(light.StateAt(t + lights[i].time_to_change_s + 1e-6), lights[i].state) << light.id << " at " << t;
    }
  }
  // light_w_eb's stop line stop_w_eb lies across main_ew's eastbound lanes at s = 3.5 m (x = -3.5).
  const auto lights = world.TrafficLights();
  const auto it = std::find_if(lights.begin(), lights.end(), [](const auto& l) { return l.id == "light_w_eb"; });
  ASSERT_NE(it, lights.end());
  EXPECT_EQ(it->stop_line, "stop_w_eb");
  EXPECT_NEAR(it->stop_line_left_virtual.x(), -3.5, 1e-9);
}

TEST(VirtualWorld, ReportsTheCutInCollisionWithItsTimeToCollisionBeforeContact) {
  VirtualWorld world(CutInConfig());
  int ticks = 0;
  std::vector<CollisionEvent> reported;
  for (int k = 0; k < 1000; ++k) {  // 20 s
    const double t_s = ticks * 0.02;
    const std::int64_t t_ns = kT0Ns + ticks * kTickNs;
    ++ticks;
    const StepResult result = world.Step(t_ns, PoseOf(BlindEgo(world, t_s), t_ns));
    reported.insert(reported.end(), result.new_collisions.begin(), result.new_collisions.end());
  }
  ASSERT_FALSE(reported.empty()) << "the blind ego should run into the braking cutter";
  const CollisionEvent& hit = reported.front();
  std::printf("collision with %s at %.2f s, (%.3f, %.3f), min TTC before %.3f s\n", hit.other.c_str(), hit.time_s,
              hit.position_virtual.x(), hit.position_virtual.y(), hit.min_ttc_before_s);
  EXPECT_EQ(hit.other, "cutter");
  EXPECT_TRUE(hit.other_is_agent);
  // The cutter stands from 9.5 s 0.6 m ahead of the ego's bumper: contact ~1.2 s later.
  EXPECT_GT(hit.time_s, 9.5);
  EXPECT_LT(hit.time_s, 11.5);
  EXPECT_EQ(hit.t_ns, kT0Ns + static_cast<std::int64_t>(std::llround(hit.time_s / 0.02)) * kTickNs);
  // Closing at up to 0.5 m/s from 0.6 m: the TTC fell well below 3 s, and stayed above 0
  // before contact (the contact tick itself is excluded).
  EXPECT_GT(hit.min_ttc_before_s, 0.0);
  EXPECT_LT(hit.min_ttc_before_s, 1.0);
  // The contact point is between the ego's front bumper and the cutter's rear, in lane 0.
  const vehicle::VehicleState ego = BlindEgo(world, hit.time_s);
  const double ego_front = ego.x + world.config().ego.footprint_center_offset_m + world.config().ego.length_m / 2;
  EXPECT_NEAR(hit.position_virtual.x(), ego_front, 0.05);
  EXPECT_NEAR(hit.position_virtual.y(), -0.675, 0.15);
  EXPECT_EQ(world.status().collisions.size(), reported.size());
  // Fired events carry the scenario time of their tick, in firing order.
  const auto& fired = world.status().fired_events;
  ASSERT_GE(fired.size(), 3U);
  EXPECT_EQ(fired[0].id, "cutter/accelerate");
  EXPECT_NEAR(fired[0].time_s, 4.0, 0.02 + 1e-9);
  EXPECT_EQ(fired[1].id, "cutter/cut_in");
  for (std::size_t i = 1; i < fired.size(); ++i) EXPECT_GE(fired[i].time_s, fired[i - 1].time_s);
}

/// Drives to 9.8 s: the cutter stands in lane 0 ahead of the ego.
class CutInStanding : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new VirtualWorld(CutInConfig());
    int ticks = 0;
    Drive(*world_, ticks, 491);  // last tick at 9.8 s
  }
  static void TearDownTestSuite() {
    delete world_;
    world_ = nullptr;
  }
  static vehicle::VehicleState Ego() { return BlindEgo(*world_, world_->status().time_s); }
  static VirtualWorld* world_;
};
VirtualWorld* CutInStanding::world_ = nullptr;

TEST_F(CutInStanding, TheCameraSeesTheCutterAtItsDistance) {
  ASSERT_NEAR(world_->status().time_s, 9.8, 1e-9);
  const Obstacle& cutter = world_->obstacles().at(0);
  ASSERT_NEAR(cutter.speed_mps, 0.0, 1e-12) << "the cutter should be standing";
  const vehicle::VehicleState ego = Ego();
  const Eigen::Isometry3d X_virtual_base = vehicle::Pose3(ego, 0);
  const CameraRender frame = world_->RenderCamera(kT0Ns + 490 * kTickNs, X_virtual_base);
  EXPECT_TRUE(frame.X_virtual_base.isApprox(X_virtual_base));
  // The render has the overscan margin; its centre is the optical axis.
  ASSERT_EQ(frame.rgb.cols, world_->config().camera.width + 2 * world_->config().camera_overscan_px);
  ASSERT_EQ(frame.rgb.rows, world_->config().camera.height + 2 * world_->config().camera_overscan_px);
  const int u = frame.rgb.cols / 2;
  const int v = frame.rgb.rows / 2;
  EXPECT_EQ(frame.instances.at<std::uint16_t>(v, u), cutter.instance);
  // Both face east in lane 0: the optical axis meets the cutter's rear face, whose distance
  // along the axis is rear x - camera x.
  const double rear_x = cutter.X_virtual_obstacle.translation().x() - cutter.size.x() / 2;
  const double expected = rear_x - frame.X_virtual_camera.translation().x();
  ASSERT_GT(expected, 0.2);
  EXPECT_NEAR(frame.depth.at<float>(v, u), expected, 0.05);
  EXPECT_EQ(frame.rgb.type(), CV_8UC3);
}

// The cutter is drawn as a car mesh filling its box (svr/sim/agent_mesh.h): every return lies
// in the box, and the nearest ones, from its back (body, lamps, bumper), lie within the body's
// end inset of 3 % of the length from the box's rear face.
TEST_F(CutInStanding, LidarPointsOfTheCutterLieInItsBoxUpToItsRearFace) {
  constexpr double kBodyEndInset = 0.03;  // of the length, agent_mesh.h
  const Obstacle& cutter = world_->obstacles().at(0);
  const LidarRender scan = world_->RenderLidar(kT0Ns, vehicle::Pose3(Ego(), 0));
  const Eigen::Isometry3d X_obstacle_lidar = cutter.X_virtual_obstacle.inverse() * scan.X_virtual_lidar;
  const Eigen::Vector3d half = cutter.size / 2;
  int on_cutter = 0;
  double rearmost_x = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.instances[i] != cutter.instance) continue;
    ++on_cutter;
    const Eigen::Vector3d p = X_obstacle_lidar * scan.points[i].position.cast<double>();
    ASSERT_TRUE((p.cwiseAbs() - half).maxCoeff() < kOnSurfaceM) << p.transpose();
    rearmost_x = std::min(rearmost_x, p.x());
  }
  EXPECT_GT(on_cutter, 20);
  EXPECT_LT(rearmost_x + half.x(), kBodyEndInset * cutter.size.x() + kOnSurfaceM) << rearmost_x;
}

TEST_F(CutInStanding, TheEgoNeverAppearsInItsOwnLidar) {
  // No minimum range: a body in the scene would return points right at the sensor.
  VirtualWorldConfig config = CutInConfig();
  config.lidar.min_range_m = 0;
  VirtualWorld world(config);
  int ticks = 0;
  // Up to 10 s: later the blind ego runs into the cutter, whose points then are inside it.
  for (int second = 0; second < 10; ++second) {
    Drive(world, ticks, 50);
    const vehicle::VehicleState ego = BlindEgo(world, world.status().time_s);
    const vehicle::Footprint body = vehicle::FootprintOf(ego, config.ego);
    const LidarRender scan = world.RenderLidar(kT0Ns, vehicle::Pose3(ego, 0));
    ASSERT_FALSE(scan.points.empty());
    for (const svr::LidarPoint& point : scan.points) {
      const Eigen::Vector3d p = scan.X_virtual_lidar * point.position.cast<double>();
      ASSERT_FALSE(body.Contains(p.head<2>()) && p.z() > 0.01 && p.z() < config.ego.height_m)
          << "point " << p.transpose() << " inside the ego at t = " << world.status().time_s;
    }
  }
}

TEST_F(CutInStanding, APoseAtTimeSweepIsCastFromEachColumnsPose) {
  // A base moving at 1 m/s forward: the sweep starts at t_ns and takes one period (the
  // robot's lidar: 20 Hz, 50 ms).
  const std::int64_t start = kT0Ns + 123;
  std::vector<std::int64_t> asked;
  const Eigen::Isometry3d X0 = vehicle::Pose3(Ego(), 0);
  const LidarRender scan = world_->RenderLidar(start, [&](std::int64_t t_ns) {
    asked.push_back(t_ns);
    Eigen::Isometry3d X = X0;
    X.translation().x() += 1.0 * static_cast<double>(t_ns - start) * 1e-9;
    return X;
  });
  ASSERT_EQ(asked.size(), static_cast<std::size_t>(world_->config().lidar.horizontal_samples));
  EXPECT_EQ(asked.front(), start);
  ASSERT_DOUBLE_EQ(world_->config().lidar.rate_hz, 20.0);
  // Column j fires at j / (1800 * 20 Hz) s after the start, to the nanosecond.
  EXPECT_EQ(asked[900], start + 25'000'000);
  EXPECT_EQ(scan.stamp_ns, start);
  EXPECT_TRUE(scan.X_virtual_base.isApprox(X0, 1e-12));
  EXPECT_GT(scan.points.back().time_offset_s, 0.045F);
}

TEST(VirtualWorld, DisabledSensorsSaySo) {
  VirtualWorldConfig config = CutInConfig();
  config.lidar_enabled = false;
  config.camera_enabled = false;
  VirtualWorld world(config);
  try {
    world.RenderLidar(0, Eigen::Isometry3d::Identity());
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the lidar is disabled"));
  }
  EXPECT_THROW(world.RenderCamera(0, Eigen::Isometry3d::Identity()), std::logic_error);
}

TEST(VirtualWorld, LoadsTheTwinNotThePhysicalWorld) {
  VirtualWorld world(CutInConfig());
  EXPECT_TRUE(world.twin().X_physical_virtual.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(world.twin().name, "mocam_city");
  EXPECT_TRUE(world.twin().ObjectIdOf(world.first_agent_instance()).empty());
  EXPECT_FALSE(world.twin().ObjectIdOf(static_cast<world::InstanceId>(world.first_agent_instance() - 1)).empty());
}

// The cut-in with its cutter physical: the virtual world keeps it in the obstacle list (for
// privileged drivers) but neither its camera nor its lidar draws it; the real sensors do.
TEST(VirtualWorld, APhysicalAgentIsAnObstacleButNotRendered) {
  world::World twin = world::LoadWorld(scenario::ScenarioWorldPaths(CutInPath()).first);
  scenario::Scenario cut_in = scenario::LoadScenario(CutInPath(), twin);
  scenario::MakeAgentsPhysical(cut_in);
  VirtualWorld world(std::move(twin), std::move(cut_in), CutInConfig());
  int ticks = 0;
  Drive(world, ticks, 491);  // 9.8 s: the cutter stands in lane 0 ahead of the ego (CutInStanding)
  ASSERT_EQ(world.obstacles().size(), 1U);
  const Obstacle& cutter = world.obstacles()[0];
  EXPECT_EQ(cutter.id, "cutter");
  const Eigen::Isometry3d X_virtual_base = vehicle::Pose3(BlindEgo(world, world.status().time_s), 0);
  const CameraRender frame = world.RenderCamera(kT0Ns + 490 * kTickNs, X_virtual_base);
  EXPECT_EQ(cv::countNonZero(frame.instances == cutter.instance), 0);
  const LidarRender scan = world.RenderLidar(kT0Ns + 490 * kTickNs, X_virtual_base);
  EXPECT_EQ(std::count(scan.instances.begin(), scan.instances.end(), cutter.instance), 0);
  EXPECT_FALSE(scan.points.empty());
}

}  // namespace
}  // namespace svr::virtual_world
