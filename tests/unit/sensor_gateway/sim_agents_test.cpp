// SimAgents: the gateway sim's physical agents, driven by the scenario against the robot's
// true state in the physical world and placed in the PhysicalSim (its lidar sees them, the
// robot stops at them).

#include "svr/gateway/sim_agents.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "svr/gateway/sim_source_config.h"

namespace svr::gateway {
namespace {

constexpr Nanoseconds kStepNs = 5'000'000;  // the default 200 Hz physics step

struct Scans : sim::SimSink {
  std::vector<sim::LidarEvent> lidar;
  void OnLidar(const sim::LidarEvent& e) override { lidar.push_back(e); }
};

sim::PhysicalSimConfig LidarOnly() {
  sim::PhysicalSimConfig config;
  config.imu.enabled = false;
  config.camera.enabled = false;
  config.wheel_odometry.enabled = false;
  config.clock.enabled = false;
  config.lidar.range_noise_sigma_m = 0;
  return config;
}

// The shipped cut-in with `agents: all`: the cutter, 0.5 m behind the robot in the next lane,
// drives past it in the physical world; the robot's lidar returns from it, and it moved.
TEST(SimAgents, DrivesTheScenariosAgentsInThePhysicalWorldWhereTheLidarSeesThem) {
  SimSourceConfig config;
  config.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/cut_in.yaml";
  config.agents = SimAgentSelection::kAll;
  const vehicle::VehicleParams params;
  const SimWorldSetup setup = LoadSimWorld(config, params);
  sim::PhysicalSim sim(setup.physical, params, setup.initial_state, LidarOnly());
  SimAgents agents(*setup.scenario, setup.physical, params, sim);
  ASSERT_EQ(agents.size(), 1U);
  ASSERT_EQ(sim.agent_count(), 1U);
  const world::InstanceId cutter = agents.runner()->agents()[0].instance;
  const world::Pose2 start = agents.runner()->agents()[0].pose;
  Scans scans;
  for (int k = 0; k < 200; ++k) {  // 1 s
    sim.AdvanceBy(kStepNs, scans);
    agents.Step(1e-9 * kStepNs);
  }
  const world::Pose2 now = agents.runner()->agents()[0].pose;
  EXPECT_NEAR(std::hypot(now.x - start.x, now.y - start.y), 0.5, 0.01);  // 1 s at 0.5 m/s
  ASSERT_FALSE(scans.lidar.empty());
  const auto& instances = scans.lidar.back().scan.instances;
  EXPECT_GT(std::count(instances.begin(), instances.end(), cutter), 10);
}

TEST(SimAgents, WithoutPhysicalAgentsItAddsNothing) {
  SimSourceConfig config;
  config.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/cut_in.yaml";
  const vehicle::VehicleParams params;
  const SimWorldSetup setup = LoadSimWorld(config, params);  // agents: physical, the file marks none
  sim::PhysicalSim sim(setup.physical, params, setup.initial_state, LidarOnly());
  SimAgents agents(*setup.scenario, setup.physical, params, sim);
  EXPECT_EQ(agents.size(), 0U);
  EXPECT_EQ(sim.agent_count(), 0U);
  agents.Step(0.005);  // does nothing
}

}  // namespace
}  // namespace svr::gateway
