#include "svr/sim/physical_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/world/perturbation.h"
#include "svr/world/world_loader.h"

namespace svr::sim {
namespace {

constexpr Nanoseconds kMs = 1'000'000;
constexpr Nanoseconds kSecond = 1'000'000'000;
constexpr double kDeg = M_PI / 180;

// A closed square room of walls centred on the origin of V: wall centres at +-4 m, 0.1 m
// thick (inner faces at +-3.95 m), 2 m high, and nothing else. The physical world moves it by
// X_physical_virtual = (0.3, -0.2, 5 deg).
constexpr double kInnerFaceM = 3.95;
world::World RoomTwin() {
  return world::LoadWorldFromString(
      "name: room\n"
      "walls:\n"
      "  - {id: room_walls, closed: true, points: [-4, -4, 4, -4, 4, 4, -4, 4], height_m: 2, thickness_m: 0.1}\n",
      "room.yaml");
}

world::World RoomPhysical() {
  const world::Perturbation perturbation = world::LoadPerturbationFromString(
      "world: room\n"
      "offset: {x: 0.3, y: -0.2, yaw_deg: 5}\n",
      "room.physical.yaml");
  return world::ApplyPerturbation(RoomTwin(), perturbation);
}

/// Small, fast sensors for the counting tests: 360 lidar columns, a 64 x 48 camera.
PhysicalSimConfig SmallConfig() {
  PhysicalSimConfig config;
  config.lidar.horizontal_samples = 360;
  config.camera_model.width = 64;
  config.camera_model.height = 48;
  config.camera_model.fx = config.camera_model.fy = 40;
  config.camera_model.cx = 31.5;
  config.camera_model.cy = 23.5;
  return config;
}

/// Records every event.
struct Recorder : SimSink {
  std::vector<ImuEvent> imu;
  std::vector<LidarEvent> lidar;
  std::vector<CameraEvent> camera;
  std::vector<WheelOdometryEvent> odometry;
  std::vector<GroundTruthEvent> truth;
  std::vector<Nanoseconds> clock;
  std::vector<Nanoseconds> order;  // delivery times, in delivery order

  void OnImu(const ImuEvent& e) override {
    imu.push_back(e);
    order.push_back(e.stamp_ns);
  }
  void OnLidar(const LidarEvent& e) override {
    lidar.push_back(e);
    order.push_back(e.end_ns);
  }
  void OnCamera(const CameraEvent& e) override {
    camera.push_back(e);
    order.push_back(e.stamp_ns);
  }
  void OnWheelOdometry(const WheelOdometryEvent& e) override {
    odometry.push_back(e);
    order.push_back(e.stamp_ns);
  }
  void OnGroundTruth(const GroundTruthEvent& e) override {
    truth.push_back(e);
    order.push_back(e.stamp_ns);
  }
  void OnClock(Nanoseconds t) override {
    clock.push_back(t);
    order.push_back(t);
  }
};

vehicle::VehicleState StartAt(double x, double y, double yaw, double speed = 0) {
  vehicle::VehicleState s;
  s.x = x;
  s.y = y;
  s.yaw = yaw;
  s.speed = speed;
  return s;
}

TEST(PhysicalSim, StreamCountsOverOneSecondMatchTheirRates) {
  const Nanoseconds start = 5 * kSecond;
  PhysicalSimConfig config = SmallConfig();
  config.start_ns = start;
  PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), config);
  Recorder rec;
  sim.AdvanceTo(start + kSecond, rec);
  EXPECT_EQ(sim.now(), start + kSecond);
  // Samples at start + k / rate in [start, start + 1 s).
  EXPECT_EQ(rec.imu.size(), 200u);
  EXPECT_EQ(rec.camera.size(), 15u);
  EXPECT_EQ(rec.odometry.size(), 50u);
  EXPECT_EQ(rec.truth.size(), 100u);
  EXPECT_EQ(rec.clock.size(), 100u);
  // Scans are delivered at the end of their 50 ms sweep: the 20th (stamp 950 ms) ends at 1 s.
  ASSERT_EQ(rec.lidar.size(), 19u);
  EXPECT_EQ(sim.stats().imu, 200u);
  Recorder more;
  sim.AdvanceTo(start + kSecond + 1, more);
  ASSERT_EQ(more.lidar.size(), 1u);
  EXPECT_EQ(more.lidar[0].stamp_ns, start + 950 * kMs);
  EXPECT_EQ(more.lidar[0].end_ns, start + kSecond);

  for (std::size_t k = 0; k < rec.imu.size(); ++k) EXPECT_EQ(rec.imu[k].stamp_ns, start + static_cast<Nanoseconds>(k) * 5 * kMs);
  for (std::size_t k = 0; k < rec.lidar.size(); ++k) {
    EXPECT_EQ(rec.lidar[k].stamp_ns, start + static_cast<Nanoseconds>(k) * 50 * kMs);
    EXPECT_EQ(rec.lidar[k].end_ns, start + static_cast<Nanoseconds>(k + 1) * 50 * kMs);
  }
  // 1e9 / 15 is not whole nanoseconds: each stamp is rounded from k, without drift.
  EXPECT_EQ(rec.camera[1].stamp_ns, start + 66'666'667);
  EXPECT_EQ(rec.camera[14].stamp_ns, start + 933'333'333);
  EXPECT_EQ(rec.camera[14].frame_index, 14u);
  // The models see scenario time: seconds since the start.
  EXPECT_DOUBLE_EQ(rec.imu[200 - 1].sample.t, 0.995);
  EXPECT_TRUE(std::is_sorted(rec.order.begin(), rec.order.end()));
}

TEST(PhysicalSim, ChunkedAdvanceDeliversTheSameSamples) {
  PhysicalSim whole(RoomPhysical(), {}, StartAt(0, 0, 0), SmallConfig());
  PhysicalSim chunked(RoomPhysical(), {}, StartAt(0, 0, 0), SmallConfig());
  vehicle::ActuatorCommand cmd;
  cmd.throttle = 0.8;
  cmd.steer = 0.5;
  whole.SetCommand(cmd);
  chunked.SetCommand(cmd);
  Recorder a;
  Recorder b;
  whole.AdvanceTo(500 * kMs, a);
  for (Nanoseconds t = 7 * kMs; t < 500 * kMs; t += 7 * kMs) chunked.AdvanceTo(t, b);
  chunked.AdvanceTo(500 * kMs, b);
  ASSERT_EQ(a.order, b.order);
  ASSERT_EQ(a.imu.size(), b.imu.size());
  for (std::size_t i = 0; i < a.imu.size(); ++i) EXPECT_EQ(a.imu[i].sample.accel, b.imu[i].sample.accel);
  ASSERT_EQ(a.lidar.size(), b.lidar.size());
  EXPECT_EQ(a.lidar.back().scan.points.size(), b.lidar.back().scan.points.size());
  EXPECT_EQ(a.truth.back().state.x, b.truth.back().state.x);
}

TEST(PhysicalSim, DisabledSensorsProduceNothingAndRenderNothing) {
  PhysicalSimConfig config = SmallConfig();
  config.imu.enabled = false;
  config.lidar_enabled = false;
  config.camera.enabled = false;
  config.wheel_odometry.enabled = false;
  config.ground_truth.enabled = false;
  config.clock.enabled = false;
  PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), config);
  Recorder rec;
  sim.AdvanceTo(kSecond, rec);
  EXPECT_TRUE(rec.order.empty());
  EXPECT_EQ(sim.stats().lidar_wall_s, 0.0);
  EXPECT_EQ(sim.stats().camera_wall_s, 0.0);
  EXPECT_EQ(sim.stats().physics_steps, 199u);  // boundaries at 5 ms .. 995 ms
}

TEST(PhysicalSim, EachSensorHasItsOwnRate) {
  PhysicalSimConfig config = SmallConfig();
  config.imu.rate_hz = 100;
  config.lidar.rate_hz = 10;
  config.camera.rate_hz = 4;
  config.camera.enabled = true;
  config.wheel_odometry.enabled = false;
  PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), config);
  Recorder rec;
  sim.AdvanceTo(kSecond, rec);
  EXPECT_EQ(rec.imu.size(), 100u);
  EXPECT_EQ(rec.lidar.size(), 9u);
  EXPECT_EQ(rec.camera.size(), 4u);
  EXPECT_EQ(rec.odometry.size(), 0u);
}

TEST(PhysicalSim, StraightFullThrottleDriveFollowsTheBicycleModel) {
  const vehicle::VehicleParams params;
  const vehicle::VehicleState start = StartAt(-1, 0.5, 0.3);
  PhysicalSimConfig config = SmallConfig();
  config.lidar_enabled = false;
  config.camera.enabled = false;
  PhysicalSim sim(RoomPhysical(), params, start, config);
  vehicle::ActuatorCommand full;
  full.throttle = 1;
  sim.SetCommand(full);
  Recorder rec;
  sim.AdvanceTo(kSecond, rec);

  // The same physics by hand: 198 steps of 5 ms reach the ground-truth sample at 990 ms.
  const vehicle::BicycleModel model(params);
  vehicle::VehicleState expected = start;
  for (int i = 0; i < 198; ++i) expected = model.Step(expected, full, 0.005);
  const GroundTruthEvent& last = rec.truth.back();
  ASSERT_EQ(last.stamp_ns, 990 * kMs);
  EXPECT_DOUBLE_EQ(last.state.x, expected.x);
  EXPECT_DOUBLE_EQ(last.state.y, expected.y);
  EXPECT_DOUBLE_EQ(last.state.speed, expected.speed);
  // And it did drive forward along its heading: full throttle 1 m/s^2 less 0.2 m/s^2 rolling
  // and 0.1/s drag gives about 0.8 m/s after 1 s and ~0.39 m travelled.
  const double travelled = std::hypot(last.state.x - start.x, last.state.y - start.y);
  EXPECT_NEAR(travelled, 0.39, 0.03);
  EXPECT_NEAR(std::atan2(last.state.y - start.y, last.state.x - start.x), 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(last.twist.linear_base.x(), last.state.speed);
  EXPECT_EQ(last.twist.angular_base.z(), 0.0);
}

TEST(PhysicalSim, CommandTakesEffectAtTheNextPhysicsBoundary) {
  PhysicalSimConfig config = SmallConfig();
  config.lidar_enabled = false;
  config.camera.enabled = false;
  PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), config);
  Recorder rec;
  sim.AdvanceTo(12 * kMs, rec);  // boundaries 0, 5, 10 ms processed with no throttle
  vehicle::ActuatorCommand cmd;
  cmd.throttle = 1;
  sim.SetCommand(cmd);
  sim.AdvanceTo(15 * kMs + 1, rec);  // boundary 15 ms latches it; 10..15 ms still coasts
  EXPECT_EQ(sim.state().speed, 0.0);
  sim.AdvanceTo(20 * kMs + 1, rec);
  EXPECT_GT(sim.state().speed, 0.0);
  EXPECT_EQ(sim.next_physics_ns(), 25 * kMs);
}

// Deskewing each point with its own time and the true trajectory puts it on the physical
// room's surfaces; ignoring the motion does not.
TEST(PhysicalSim, LidarPointTimesSpanTheSweepAndDeskewOntoThePhysicalWalls) {
  const world::World physical = RoomPhysical();
  PhysicalSimConfig config = SmallConfig();
  config.lidar.range_noise_sigma_m = 0;
  config.camera.enabled = false;
  const vehicle::VehicleParams params;
  // At the speed limit with full throttle the speed stays exactly 1 m/s: x(t) = x0 + t.
  const double x0 = -1.0;
  const vehicle::VehicleState start = StartAt(x0, 0.2, 0, params.max_speed_m_s);
  PhysicalSim sim(physical, params, start, config);
  vehicle::ActuatorCommand full;
  full.throttle = 1;
  sim.SetCommand(full);
  Recorder rec;
  sim.AdvanceTo(300 * kMs, rec);
  ASSERT_GE(rec.lidar.size(), 5u);
  const LidarEvent& scan = rec.lidar[4];  // stamp 200 ms, sweep 200..250 ms
  ASSERT_GT(scan.scan.points.size(), 1000u);

  const double period_s = 1.0 / config.lidar.rate_hz;
  const Eigen::Isometry3d X_virtual_physical = sim.X_physical_virtual().inverse();
  // Distance to the room's surfaces in V: the inner wall faces or the floor.
  const auto surface_distance = [&](const Eigen::Vector3d& p_P) {
    const Eigen::Vector3d q = X_virtual_physical * p_P;
    return std::min({std::abs(std::abs(q.x()) - kInnerFaceM), std::abs(std::abs(q.y()) - kInnerFaceM), std::abs(q.z())});
  };
  const auto X_physical_lidar_at = [&](double t_s) {
    vehicle::VehicleState s = start;
    s.x = x0 + params.max_speed_m_s * t_s;
    return vehicle::Pose3(s, 0) * config.lidar.X_base_lidar;
  };
  const double scan_start_s = NsToSeconds(scan.stamp_ns);
  EXPECT_TRUE(scan.scan.X_world_lidar.isApprox(X_physical_lidar_at(scan_start_s), 1e-12));

  double worst_deskewed = 0;
  double worst_naive = 0;
  float previous_time = 0;
  for (const svr::LidarPoint& point : scan.scan.points) {
    ASSERT_GE(point.time_offset_s, 0.0f);
    ASSERT_LT(point.time_offset_s, period_s);
    ASSERT_GE(point.time_offset_s, previous_time);  // column order = time order
    previous_time = point.time_offset_s;
    const Eigen::Vector3d p_L = point.position.cast<double>();
    worst_deskewed = std::max(worst_deskewed, surface_distance(X_physical_lidar_at(scan_start_s + point.time_offset_s) * p_L));
    worst_naive = std::max(worst_naive, surface_distance(scan.scan.X_world_lidar * p_L));
  }
  EXPECT_GT(previous_time, 0.9 * period_s);  // the last columns fire near the end
  // Ideal ranges; float positions (~1e-6 m) and the ray caster's float distances: 5 mm.
  EXPECT_LT(worst_deskewed, 0.005);
  // Without deskewing the front wall is off by up to v * period = 5 cm.
  EXPECT_GT(worst_naive, 0.03);
}

TEST(PhysicalSim, GroundTruthCarriesTheWorldsCalibrationOffset) {
  const world::World physical = RoomPhysical();
  PhysicalSim sim(physical, {}, StartAt(1.0, -0.5, 0.7), SmallConfig());
  const Eigen::Isometry3d expected_offset = world::PlanarOffset(0.3, -0.2, 5 * kDeg);
  EXPECT_TRUE(sim.X_physical_virtual().isApprox(expected_offset, 1e-12));
  Recorder rec;
  sim.AdvanceTo(20 * kMs, rec);
  ASSERT_FALSE(rec.truth.empty());
  const GroundTruthEvent& gt = rec.truth.front();
  EXPECT_TRUE(gt.X_physical_base.translation().isApprox(Eigen::Vector3d(1.0, -0.5, 0), 1e-12));
  EXPECT_TRUE((expected_offset * gt.X_virtual_base).isApprox(gt.X_physical_base, 1e-12));
  // The twin pose: yaw 0.7 - 5 deg.
  const Eigen::Matrix3d R = gt.X_virtual_base.linear();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.7 - 5 * kDeg, 1e-12);
}

TEST(PhysicalSim, SameSeedSameSamplesOtherSeedOtherNoise) {
  const auto run = [](std::uint64_t seed) {
    PhysicalSimConfig config = SmallConfig();
    config.camera.enabled = false;
    ApplyNoise(seed, NoisePreset::kRealistic, config);
    PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), config);
    Recorder rec;
    sim.AdvanceTo(120 * kMs, rec);
    return rec;
  };
  const Recorder a = run(7);
  const Recorder b = run(7);
  const Recorder c = run(8);
  ASSERT_EQ(a.imu.size(), b.imu.size());
  EXPECT_EQ(a.imu[3].sample.accel, b.imu[3].sample.accel);
  EXPECT_NE(a.imu[3].sample.accel, c.imu[3].sample.accel);
  ASSERT_FALSE(a.lidar.empty());
  ASSERT_EQ(a.lidar[0].scan.points.size(), b.lidar[0].scan.points.size());
  EXPECT_EQ(a.lidar[0].scan.points[100].position, b.lidar[0].scan.points[100].position);
}

TEST(PhysicalSim, RejectsBadConfigAndCommands) {
  PhysicalSimConfig config = SmallConfig();
  config.camera.rate_hz = 0;
  EXPECT_THAT([&] { PhysicalSim(RoomPhysical(), {}, StartAt(0, 0, 0), config); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("PhysicalSimConfig.camera.rate_hz")));
  EXPECT_THAT([&] { PhysicalSim(RoomPhysical(), {}, StartAt(std::nan(""), 0, 0), SmallConfig()); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("initial_state.x")));
  PhysicalSim sim(RoomPhysical(), {}, StartAt(0, 0, 0), SmallConfig());
  vehicle::ActuatorCommand bad;
  bad.throttle = std::nan("");
  EXPECT_THAT([&] { sim.SetCommand(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("throttle must be finite")));
}

}  // namespace
}  // namespace svr::sim
