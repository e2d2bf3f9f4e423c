// The closed loop as separate processes, as deploy/run_scenario.sh starts it: every topic of
// docs/topics.md marked "in a sim run" shows in `svr topic list`; and when the commanding
// process dies the gateway's watchdog stops the robot within the timeout plus the braking
// distance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <iostream>
#include <sstream>
#include <mutex>
#include <optional>
#include <set>

#include "nav_msgs/msg/Odometry.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/time.h"
#include "svr/vehicle/bicycle.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveStatus.h"
#include "robot_observer.h"
#include "test_domain.h"
#include "test_process.h"

namespace svr::testing {
namespace {

const std::string kBin = SVR_BINARY_DIR;
const std::string kSrc = SVR_SOURCE_DIR;

/// The four closed-loop services of the cut-in scenario (gateway, colocation, virtual world,
/// policy) as processes on a private domain, observed.
class ClosedLoopProcesses : public ::testing::Test {
 protected:
  void SetUp() override {
    UsePrivateDomain();
    observer_ = std::make_unique<RobotObserver>("closed_loop_observer");
    const std::string scenario = kSrc + "/deploy/scenarios/cut_in.yaml";
    // Colocation in place of the passthrough: the robot starts standing so it can initialise.
    gateway_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        kBin + "/services/sensor_gateway/node/svr_sensor_gateway", "-c", kSrc + "/deploy/config/sensor_gateway.yaml",
        "--scenario", scenario, "--start-at-rest", "--log-level", "warn"});
    colocation_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        kBin + "/services/colocation/node/svr_colocation", "-c", kSrc + "/deploy/config/colocation.yaml", "--scenario",
        scenario, "--log-level", "warn"});
    world_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        kBin + "/services/virtual_world/node/svr_virtual_world", "-c", kSrc + "/deploy/config/virtual_world.yaml",
        "--scenario", scenario, "--ego-pose", "colocation", "--log-level", "warn"});
    // The policy talks UDP only (as from another host): killing it leaves no shared memory behind.
    const std::string profile = WriteUdpOnlyProfile(::testing::TempDir() + "/svr_udp_only.xml");
    ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);
    policy_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        kBin + "/services/policy/node/svr_policy", "-c", kSrc + "/deploy/config/policy.yaml", "--scenario", scenario,
        "--hold-without-pose", "--log-level", "warn"});
    ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    // Started: the robot drives under the expert (sim time starts at 1 s).
    ASSERT_TRUE(WaitUntil([&] { return observer_->SimTimeS() > 2.0; }, std::chrono::seconds(60)))
        << "the closed loop did not start";
  }

  std::unique_ptr<RobotObserver> observer_;
  std::unique_ptr<ChildProcess> gateway_;
  std::unique_ptr<ChildProcess> colocation_;
  std::unique_ptr<ChildProcess> world_;
  std::unique_ptr<ChildProcess> policy_;
};

TEST_F(ClosedLoopProcesses, TopicListShowsEveryTopicOfASimRunAndOnlyKnownOnes) {

  // Every topic of a sim run is on the domain. Each `svr topic list` discovers the domain
  // afresh, which takes a while on a loaded machine: list until all are seen (bounded).
  CommandResult list;
  auto missing = [&] {
    std::vector<std::string> names;
    for (const dds::TopicSpec& topic : dds::KnownTopics()) {
      if (topic.in_sim_run && list.output.find(std::string(topic.name) + " ") == std::string::npos) {
        names.push_back(topic.name);
      }
    }
    return names;
  };
  for (int attempt = 0; attempt < 6 && (attempt == 0 || !missing().empty()); ++attempt) {
    list = RunCommand(kBin + "/tools/svr/svr topic list --wait 3");
    ASSERT_EQ(list.exit_code, 0) << list.output;
  }
  for (const std::string& name : missing()) {
    ADD_FAILURE() << name << " (docs/topics.md: in a sim run) is not in `svr topic list`:\n" << list.output;
  }
  // ... and every /svr topic on it is in the table.
  std::istringstream lines(list.output);
  std::set<std::string> known;
  for (const dds::TopicSpec& topic : dds::KnownTopics()) known.insert(topic.name);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("/svr/", 0) != 0) continue;
    const std::string name = line.substr(0, line.find(' '));
    EXPECT_EQ(known.count(name), 1U) << name << " is on the domain but not in svr::dds::KnownTopics()";
  }
  EXPECT_EQ(gateway_->StopWith(SIGTERM), 0);
  EXPECT_EQ(world_->StopWith(SIGTERM), 0);
  EXPECT_EQ(policy_->StopWith(SIGTERM), 0);
  EXPECT_EQ(colocation_->StopWith(SIGTERM), 0);
}

TEST_F(ClosedLoopProcesses, TheWatchdogStopsTheRobotWhenThePolicyDies) {

  // Kill the driver mid-run; the gateway must brake the robot to a stop by itself.
  // The robot stands until colocation has initialised and the virtual world runs the
  // scenario (its start-up samples the static map): wait until it really drives.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const std::vector<RobotObserver::Truth> truth = observer_->truth();
        return observer_->SimTimeS() > 4.0 && !truth.empty() && truth.back().speed > 0.35;
      },
      std::chrono::seconds(60)))
      << "the robot did not start driving";
  ASSERT_EQ(::kill(policy_->pid(), SIGKILL), 0);
  policy_->Wait(std::chrono::seconds(5));
  const double killed_at_s = observer_->SimTimeS();
  ASSERT_TRUE(WaitUntil([&] { return observer_->SimTimeS() > killed_at_s + 2.0; }, std::chrono::seconds(30)));
  EXPECT_TRUE(observer_->watchdog_seen());

  const std::optional<std::int64_t> last_command = observer_->last_command_ns();
  ASSERT_TRUE(last_command.has_value());
  const std::vector<RobotObserver::Truth> truth = observer_->truth();
  // The robot at the last command, and where and when it came to rest.
  const RobotObserver::Truth* at_command = nullptr;
  const RobotObserver::Truth* at_rest = nullptr;
  for (const RobotObserver::Truth& sample : truth) {
    if (sample.t_ns <= *last_command) at_command = &sample;
    if (sample.t_ns > *last_command && at_rest == nullptr && sample.speed == 0.0) at_rest = &sample;
  }
  ASSERT_NE(at_command, nullptr);
  ASSERT_NE(at_rest, nullptr) << "the robot never stopped after the policy died";
  const vehicle::VehicleParams params;
  const double timeout_s = 0.2;  // deploy/config/sensor_gateway.yaml
  const double v = at_command->speed;
  const double decel = params.max_brake_decel_m_s2 + params.rolling_resistance_m_s2;
  // The last command still drives for the timeout (it may speed the robot up), then the
  // watchdog brakes at full brake; one physics step (5 ms) and one ground-truth period
  // (10 ms) of slack.
  const double v_trip = std::min(params.max_speed_m_s, v + params.max_accel_m_s2 * timeout_s);
  const double max_time_s = timeout_s + v_trip / decel + 0.015;
  const double max_distance_m = (timeout_s + 0.015) * v_trip + v_trip * v_trip / (2 * decel) + 0.005;
  const double stop_time_s = static_cast<double>(at_rest->t_ns - *last_command) * 1e-9;
  const double stop_distance_m = (at_rest->p - at_command->p).norm();
  std::cout << "watchdog: last command at " << static_cast<double>(*last_command) * 1e-9 << " s at " << v
            << " m/s; at rest " << stop_time_s << " s (bound " << max_time_s << " s) and " << stop_distance_m
            << " m (bound " << max_distance_m << " m) later\n";
  EXPECT_GT(v, 0.3) << "the robot should have been driving when its driver died";
  EXPECT_LE(stop_time_s, max_time_s);
  EXPECT_LE(stop_distance_m, max_distance_m);
  // And it stays stopped.
  EXPECT_EQ(truth.back().speed, 0.0);
  EXPECT_EQ(gateway_->StopWith(SIGTERM), 0);
  EXPECT_EQ(world_->StopWith(SIGTERM), 0);
}

}  // namespace
}  // namespace svr::testing
