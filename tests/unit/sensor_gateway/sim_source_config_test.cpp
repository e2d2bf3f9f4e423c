#include "svr/gateway/sim_source_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace svr::gateway {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

SimSourceConfig Parse(const std::string& yaml) {
  return SimSourceConfig::FromConfig(ConfigNode::FromString(yaml, "/cfg/sim.yaml"));
}

TEST(SimSourceConfig, ReadsAGoodFile) {
  const SimSourceConfig c = Parse(
      "scenario: ../scenarios/cut_in.yaml\n"
      "start_time_ns: 1700000000000000000\n"
      "real_time_factor: 0.5\n"
      "seed: 42\n"
      "noise: ideal\n"
      "physics_rate_hz: 400\n"
      "imu: {rate_hz: 400}\n"
      "lidar: {enabled: true, rate_hz: 10, model: planar2d}\n"
      "camera: {enabled: false, rate_hz: 30, width: 640, height: 480}\n"
      "wheel_odometry: {rate_hz: 20}\n"
      "ground_truth: {enabled: false}\n"
      "clock: {rate_hz: 50}\n");
  EXPECT_EQ(c.scenario_path, "/scenarios/cut_in.yaml");  // relative to the file
  EXPECT_TRUE(c.world_path.empty());
  EXPECT_EQ(c.sim.start_ns, 1'700'000'000'000'000'000);
  EXPECT_EQ(c.pacer.real_time_factor, 0.5);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.noise, sim::NoisePreset::kIdeal);
  EXPECT_EQ(c.sim.imu_model.noise.accel_noise_density, 0.0);
  EXPECT_EQ(c.sim.lidar.range_noise_sigma_m, 0.0);
  EXPECT_EQ(c.sim.physics_rate_hz, 400);
  EXPECT_EQ(c.sim.imu.rate_hz, 400);
  EXPECT_EQ(c.sim.lidar.rate_hz, 10);
  EXPECT_EQ(c.sim.lidar.Elevations().size(), 1u);  // planar2d
  EXPECT_FALSE(c.sim.camera.enabled);
  EXPECT_EQ(c.sim.camera_model.width, 640);
  EXPECT_DOUBLE_EQ(c.sim.camera_model.cx, 319.5);
  EXPECT_EQ(c.sim.wheel_odometry.rate_hz, 20);
  EXPECT_FALSE(c.sim.ground_truth.enabled);
  EXPECT_EQ(c.sim.clock.rate_hz, 50);
}

TEST(SimSourceConfig, DefaultsAreTheDocumentedRates) {
  const SimSourceConfig c = Parse("world: w.yaml\nphysical: w.physical.yaml\ninitial_pose: {x: 1, y: 2, yaw_deg: 90}\n");
  EXPECT_EQ(c.world_path, "/cfg/w.yaml");
  EXPECT_EQ(c.physical_path, "/cfg/w.physical.yaml");
  EXPECT_DOUBLE_EQ(c.initial_pose.yaw, M_PI / 2);
  EXPECT_EQ(c.sim.imu.rate_hz, 200);
  EXPECT_EQ(c.sim.lidar.rate_hz, 20);
  EXPECT_EQ(c.sim.lidar.horizontal_samples, 1800);
  EXPECT_EQ(c.sim.camera.rate_hz, 15);
  EXPECT_EQ(c.sim.camera_model.width, 320);
  EXPECT_EQ(c.sim.camera_model.height, 240);
  EXPECT_EQ(c.sim.wheel_odometry.rate_hz, 50);
  EXPECT_EQ(c.pacer.real_time_factor, 1.0);
  EXPECT_EQ(c.noise, sim::NoisePreset::kRealistic);
  EXPECT_GT(c.sim.imu_model.noise.accel_noise_density, 0.0);
  // One seed, different streams per sensor.
  EXPECT_NE(c.sim.lidar.seed, c.sim.imu_model.noise.seed);
}

TEST(SimSourceConfig, UnknownKeyNamesFileKeyAndLine) {
  EXPECT_THAT([] { Parse("world: w.yaml\nimu:\n  rate_hz: 200\n  rate: 100\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("/cfg/sim.yaml: unknown key 'imu.rate' (line 4); known keys here: enabled, rate_hz")));
}

TEST(SimSourceConfig, OutOfRangeValueNamesTheKey) {
  EXPECT_THAT([] { Parse("world: w.yaml\nreal_time_factor: -1\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("/cfg/sim.yaml: key 'real_time_factor' (line 2)")));
  EXPECT_THAT([] { Parse("world: w.yaml\ncamera: {rate_hz: 0}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'camera.rate_hz' (line 2)")));
  EXPECT_THAT([] { Parse("world: w.yaml\nnoise: loud\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'noise' (line 2): must be 'realistic' or 'ideal', got 'loud'")));
}

TEST(SimSourceConfig, NeedsExactlyOneOfScenarioAndWorld) {
  EXPECT_THAT([] { Parse("seed: 1\n"); }, ThrowsMessage<ConfigError>(HasSubstr("exactly one of them")));
  EXPECT_THAT([] { Parse("scenario: s.yaml\nworld: w.yaml\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'world' (line 2)")));
  EXPECT_THAT([] { Parse("scenario: s.yaml\nphysical: p.yaml\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'physical' (line 2): not allowed with 'scenario'")));
}

TEST(SimSourceConfig, LoadSimWorldStartsOnTheScenariosLaneInThePhysicalWorld) {
  SimSourceConfig c;
  c.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/car_following.yaml";
  const SimWorldSetup setup = LoadSimWorld(c, {});
  ASSERT_TRUE(setup.scenario.has_value());
  EXPECT_EQ(setup.physical.name, "mocam_city");
  // The physical world is perturbed: its calibration offset is not the identity.
  EXPECT_FALSE(setup.physical.X_physical_virtual.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_DOUBLE_EQ(setup.initial_state.speed, 0.5);  // ego speed_mps of the scenario
}

TEST(SimSourceConfig, AgentsSelectsWhichScenarioAgentsArePhysical) {
  EXPECT_EQ(Parse("scenario: s.yaml\n").agents, SimAgentSelection::kPhysical);
  EXPECT_EQ(Parse("scenario: s.yaml\nagents: all\n").agents, SimAgentSelection::kAll);
  EXPECT_EQ(Parse("scenario: s.yaml\nagents: none\n").agents, SimAgentSelection::kNone);
  EXPECT_TRUE(Parse("scenario: s.yaml\n").sim.stop_on_contact);
  EXPECT_FALSE(Parse("scenario: s.yaml\nstop_on_contact: false\n").sim.stop_on_contact);
  EXPECT_THAT([] { Parse("scenario: s.yaml\nagents: some\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'agents' (line 2): must be 'physical', 'all' or 'none', got 'some'")));
  EXPECT_THAT([] { Parse("world: w.yaml\nagents: all\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'agents' (line 2): only with 'scenario'")));
}

TEST(SimSourceConfig, LoadSimWorldMakesEveryAgentPhysicalWithAgentsAll) {
  SimSourceConfig c;
  c.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/cut_in.yaml";
  const SimWorldSetup marked = LoadSimWorld(c, {});
  ASSERT_EQ(marked.scenario->agents.size(), 1U);
  EXPECT_FALSE(marked.scenario->agents[0].physical);  // the shipped file marks none
  c.agents = SimAgentSelection::kAll;
  EXPECT_TRUE(LoadSimWorld(c, {}).scenario->agents[0].physical);
}

constexpr Nanoseconds kSecondNs = 1'000'000'000;

// Counts the sim's samples; keeps each scan's point count.
struct SensorCounter : sim::SimSink {
  std::size_t imu = 0;
  std::size_t camera = 0;
  std::vector<std::size_t> lidar_scans;
  void OnImu(const sim::ImuEvent&) override { ++imu; }
  void OnCamera(const sim::CameraEvent&) override { ++camera; }
  void OnLidar(const sim::LidarEvent& e) override { lidar_scans.push_back(e.scan.points.size()); }
};

// The cost of the full sensor set in the city world, for deciding whether the loop keeps real
// time: Spinning16 at 20 Hz, IMU 200 Hz, camera 320 x 240 at 15 Hz, odometry, ground truth.
// Asserts the counts; prints the wall time per simulated second.
TEST(PhysicalSimCost, MocamCityFullSensorSetPerSimulatedSecond) {
  SimSourceConfig source;
  source.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/car_following.yaml";
  const vehicle::VehicleParams params;
  const SimWorldSetup setup = LoadSimWorld(source, params);
  // threads 0: the ray casters use every core; 1: what one core costs.
  for (const int threads : {0, 1}) {
    sim::PhysicalSimConfig config = source.sim;
    config.lidar.threads = threads;
    config.camera_model.threads = threads;
    sim::PhysicalSim sim(setup.physical, params, setup.initial_state, config);
    vehicle::ActuatorCommand cmd;
    cmd.throttle = 0.6;
    sim.SetCommand(cmd);
    SensorCounter rec;
    const auto wall_start = std::chrono::steady_clock::now();
    sim.AdvanceTo(2 * kSecondNs, rec);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    EXPECT_EQ(rec.imu, 400u);
    EXPECT_EQ(rec.lidar_scans.size(), 39u);
    EXPECT_EQ(rec.camera, 30u);
    ASSERT_FALSE(rec.lidar_scans.empty());
    EXPECT_GT(rec.lidar_scans.back(), 5000u);
    const double per_sim_s = wall_s / 2.0;
    const sim::PhysicalSimStats& stats = sim.stats();
    std::printf("PhysicalSim mocam_city, threads %d: %.3f s wall per simulated second (lidar %.3f s, camera %.3f s, "
                "rest %.3f s); %zu points per scan\n",
                threads, per_sim_s, stats.lidar_wall_s / 2, stats.camera_wall_s / 2,
                per_sim_s - (stats.lidar_wall_s + stats.camera_wall_s) / 2, rec.lidar_scans.back());
    RecordProperty("wall_s_per_sim_s_threads_" + std::to_string(threads), std::to_string(per_sim_s));
  }
}

}  // namespace
}  // namespace svr::gateway
