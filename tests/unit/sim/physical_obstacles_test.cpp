// PhysicalSim's physical obstacles: physical agents drawn in the physical scene (camera and
// lidar see them), and the ego's contacts with walls and agents (reported, and stopped).

#include <algorithm>
#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/sim/physical_sim.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/world_loader.h"

namespace svr::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr Nanoseconds kMs = 1'000'000;
constexpr Nanoseconds kSecond = 1'000'000'000;
constexpr world::InstanceId kAgentInstance = 100;

// A wall across the ego's way (centreline x = 1, 0.1 m thick: its face at x = 0.95), a post
// far to the side; nothing else stands.
constexpr double kWallFaceM = 0.95;
world::World WallWorld() {
  return world::LoadWorldFromString(
      "name: wall_test\n"
      "walls:\n"
      "  - {id: end_wall, points: [1, -2, 1, 2], height_m: 0.5, thickness_m: 0.1}\n"
      "cylinders:\n"
      "  - {id: post, x: -3, y: 3, radius_m: 0.05, height_m: 0.5}\n",
      "wall_test.yaml");
}

// The same ground with no wall: only the post, far away.
world::World OpenWorld() {
  return world::LoadWorldFromString(
      "name: open_test\n"
      "cylinders:\n"
      "  - {id: post, x: -3, y: 3, radius_m: 0.05, height_m: 0.5}\n",
      "open_test.yaml");
}

PhysicalSimConfig Config(bool sensors) {
  PhysicalSimConfig config;
  config.lidar_enabled = sensors;
  config.lidar.horizontal_samples = 720;
  config.lidar.range_noise_sigma_m = 0;
  config.camera.enabled = sensors;
  config.camera_model.width = 64;
  config.camera_model.height = 48;
  config.camera_model.fx = config.camera_model.fy = 40;
  config.camera_model.cx = 31.5;
  config.camera_model.cy = 23.5;
  config.imu.enabled = false;
  config.wheel_odometry.enabled = false;
  config.clock.enabled = false;
  return config;
}

world::AgentAppearance Car() {
  world::AgentAppearance car;  // LIMO-sized, 0.32 x 0.22 x 0.25 m
  car.body.name = "physical_vehicle";
  car.body.base_color = {0.05F, 0.5F, 0.55F};
  return car;
}

vehicle::VehicleState At(double x, double y, double yaw) {
  vehicle::VehicleState state;
  state.x = x;
  state.y = y;
  state.yaw = yaw;
  return state;
}

vehicle::ActuatorCommand FullThrottle() {
  vehicle::ActuatorCommand command;
  command.throttle = 1;
  return command;
}

struct Frames : SimSink {
  std::vector<CameraEvent> camera;
  std::vector<LidarEvent> lidar;
  std::vector<GroundTruthEvent> truth;
  void OnCamera(const CameraEvent& e) override { camera.push_back(e); }
  void OnLidar(const LidarEvent& e) override { lidar.push_back(e); }
  void OnGroundTruth(const GroundTruthEvent& e) override { truth.push_back(e); }
};

int PixelsOf(const cv::Mat& instances, world::InstanceId id, int* min_col = nullptr, int* max_col = nullptr) {
  int count = 0;
  int lo = instances.cols;
  int hi = -1;
  for (int r = 0; r < instances.rows; ++r) {
    for (int c = 0; c < instances.cols; ++c) {
      if (instances.at<std::uint16_t>(r, c) != id) continue;
      ++count;
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
  }
  if (min_col) *min_col = lo;
  if (max_col) *max_col = hi;
  return count;
}

// An agent 1 m ahead of the resting robot: invisible until placed, then in the camera's
// instance buffer around the image centre and in the lidar scan on its box.
TEST(PhysicalSimAgents, APlacedAgentIsSeenByTheCameraAndTheLidarWhereItStands) {
  PhysicalSim sim(OpenWorld(), {}, At(0, 0, 0), Config(true));
  EXPECT_EQ(sim.AddAgent("challenger", Car(), kAgentInstance), 0U);
  Frames before;
  sim.AdvanceTo(60 * kMs, before);  // camera frame at 0, lidar scan 0..50 ms
  ASSERT_EQ(before.camera.size(), 1U);
  ASSERT_EQ(before.lidar.size(), 1U);
  EXPECT_EQ(PixelsOf(before.camera[0].frame.instances, kAgentInstance), 0);
  EXPECT_EQ(std::count(before.lidar[0].scan.instances.begin(), before.lidar[0].scan.instances.end(), kAgentInstance), 0);

  const world::Pose2 X_physical_agent{1.0, 0.0, 0.0};
  sim.SetAgentPoses({X_physical_agent});
  Frames after;
  sim.AdvanceTo(200 * kMs, after);  // camera frame at 66.7 ms, scans from 50 ms
  ASSERT_GE(after.camera.size(), 1U);
  ASSERT_GE(after.lidar.size(), 1U);
  int lo = 0;
  int hi = 0;
  // Its rear face, 0.22 m wide, stands 0.72 m ahead of the camera (0.12 m ahead of the rear
  // axle): 40 px * 0.22 / 0.72 = 12 px wide, centred on column 31.5; taller than 8 px.
  EXPECT_GT(PixelsOf(after.camera[0].frame.instances, kAgentInstance, &lo, &hi), 12 * 8);
  EXPECT_NEAR((lo + hi) / 2.0, 31.5, 2.0);
  EXPECT_NEAR(hi - lo + 1, 12, 4);

  const LidarScanResult& scan = after.lidar[0].scan;
  int on_agent = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (scan.instances[i] != kAgentInstance) continue;
    ++on_agent;
    // In P: inside the agent's box (the robot is at rest, so the scan frame is exact), 1 cm slack.
    const Eigen::Vector3d p = scan.X_world_lidar * scan.points[i].position.cast<double>();
    EXPECT_NEAR(p.x(), 1.0, 0.16 + 0.01);
    EXPECT_NEAR(p.y(), 0.0, 0.11 + 0.01);
    EXPECT_LE(p.z(), 0.25 + 0.01);
  }
  EXPECT_GT(on_agent, 10);
}

TEST(PhysicalSimContacts, DrivingIntoAWallIsOneContactAndTheRobotStopsAtIt) {
  const vehicle::VehicleParams params;
  PhysicalSim sim(WallWorld(), params, At(0, 0, 0), Config(false));
  sim.SetCommand(FullThrottle());
  Frames frames;
  sim.AdvanceTo(3 * kSecond, frames);  // 0.95 m - 0.26 m to the face: reached after about 1.5 s

  ASSERT_EQ(sim.contacts().size(), 1U);  // it keeps pushing, still one contact
  const ContactEvent& contact = sim.contacts()[0];
  EXPECT_EQ(contact.other, "end_wall");
  EXPECT_FALSE(contact.with_agent);
  EXPECT_TRUE(contact.stopped);
  EXPECT_GT(contact.ego_speed_mps, 0.5);
  EXPECT_GT(contact.time_s, 1.0);
  EXPECT_LT(contact.time_s, 2.0);
  EXPECT_GT(sim.stats().blocked_steps, 100U);
  EXPECT_EQ(sim.stats().contacts, 1U);

  // It never passed the face: every ground truth keeps the front bumper behind it, and it
  // rests within one physics step's travel (1 m/s * 5 ms) of it.
  const double front_m = params.footprint_center_offset_m + params.length_m / 2;
  for (const GroundTruthEvent& truth : frames.truth) ASSERT_LE(truth.state.x + front_m, kWallFaceM + 1e-9);
  EXPECT_GT(sim.state().x + front_m, kWallFaceM - 0.005);
  EXPECT_EQ(sim.state().speed, 0.0);
}

TEST(PhysicalSimContacts, WithoutStopOnContactTheRobotDrivesThroughAndIsReported) {
  PhysicalSimConfig config = Config(false);
  config.stop_on_contact = false;
  PhysicalSim sim(WallWorld(), {}, At(0, 0, 0), config);
  sim.SetCommand(FullThrottle());
  Frames frames;
  sim.AdvanceTo(4 * kSecond, frames);
  EXPECT_GT(sim.state().x, 1.5);  // through the wall
  ASSERT_EQ(sim.contacts().size(), 1U);
  EXPECT_FALSE(sim.contacts()[0].stopped);
  EXPECT_EQ(sim.stats().blocked_steps, 0U);
}

TEST(PhysicalSimContacts, HittingAPhysicalAgentIsReportedWithItsId) {
  const vehicle::VehicleParams params;
  PhysicalSim sim(OpenWorld(), params, At(0, 0, 0), Config(false));
  sim.AddAgent("parked", Car(), kAgentInstance);
  sim.SetAgentPoses({world::Pose2{1.2, 0.05, 0.3}});
  sim.SetCommand(FullThrottle());
  Frames frames;
  sim.AdvanceTo(3 * kSecond, frames);
  ASSERT_EQ(sim.contacts().size(), 1U);
  EXPECT_EQ(sim.contacts()[0].other, "parked");
  EXPECT_TRUE(sim.contacts()[0].with_agent);
  EXPECT_TRUE(sim.contacts()[0].stopped);
  vehicle::Footprint agent;
  agent.center = {1.2, 0.05};
  agent.yaw = 0.3;
  agent.half_length = 0.16;
  agent.half_width = 0.11;
  EXPECT_FALSE(vehicle::Overlaps(vehicle::FootprintOf(sim.state(), params), agent));
  EXPECT_LT(vehicle::Distance(vehicle::FootprintOf(sim.state(), params), agent), 0.005);
}

// An agent that drives onto the robot is a contact too, but it neither holds nor pushes it.
TEST(PhysicalSimContacts, AnAgentMovingOntoTheRobotIsReportedAndDoesNotHoldIt) {
  PhysicalSim sim(OpenWorld(), {}, At(0, 0, 0), Config(false));
  sim.AddAgent("rammer", Car(), kAgentInstance);
  sim.SetAgentPoses({world::Pose2{0.5, 0.0, 0.0}});
  Frames frames;
  sim.AdvanceTo(100 * kMs, frames);
  EXPECT_TRUE(sim.contacts().empty());
  sim.SetAgentPoses({world::Pose2{0.3, 0.0, 0.0}});  // overlapping the robot's front
  sim.SetCommand(FullThrottle());
  sim.AdvanceTo(1 * kSecond, frames);
  ASSERT_EQ(sim.contacts().size(), 1U);
  EXPECT_FALSE(sim.contacts()[0].stopped);
  EXPECT_GT(sim.state().x, 0.2);  // it drove on
}

TEST(PhysicalSimAgents, RejectsBadIdsInstancesAndPoses) {
  const world::World world = WallWorld();
  PhysicalSim sim(world, {}, At(0, 0, 0), Config(false));
  EXPECT_THAT([&] { sim.AddAgent("", Car(), kAgentInstance); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the agent id is empty")));
  const world::InstanceId wall = world.walls[0].instance;
  EXPECT_THAT([&] { sim.AddAgent("a", Car(), wall); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("agent 'a': instance " + std::to_string(wall) +
                                                             " is 0 or used by the physical world")));
  sim.AddAgent("a", Car(), kAgentInstance);
  EXPECT_THAT([&] { sim.AddAgent("a", Car(), kAgentInstance + 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("agent 'a' was added before")));
  EXPECT_THAT([&] { sim.AddAgent("b", Car(), kAgentInstance); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("instance 100 is 0 or used")));
  EXPECT_THAT([&] { sim.SetAgentPoses({}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("0 poses for 1 agents")));
  EXPECT_THAT([&] { sim.SetAgentPoses({world::Pose2{std::nan(""), 0, 0}}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the pose of agent 'a' is not finite")));
}

}  // namespace
}  // namespace svr::sim
