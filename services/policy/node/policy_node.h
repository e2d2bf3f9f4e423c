#pragma once

// The policy service's DDS side: the driver (svr/policy/policy.h) at its control rate on the
// node's clock, and the route planner's high-level command.
//
// Config file (deploy/config/policy.yaml):
//
//   scenario: ../scenarios/cut_in.yaml   # the route and cruise speed (relative to this file)
//   driver: expert                       # expert | cruise (expert blind to obstacles and lights) | teleop
//   rate_hz: 20                          # drive commands per second
//   route_command_rate_hz: 10
//   announce_distance_m: 1.5             # a turn is announced this far before its junction
//   hold_without_pose: false             # brake while there is no fresh ego pose (colocation runs)
//   teleop:                              # driver teleop only (svr/policy/teleop.h)
//     device: /dev/input/js0             # Linux joystick API
//     steer_axis: 0                      # and invert_steer, steer_gain, throttle_axis,
//     estop_button: 0                    # brake_axis, throttle/brake_released/_pressed,
//     mode_button: 1                     # mode_button (-1 = none)

#include <atomic>
#include <memory>
#include <string>

#include "svr/base/config.h"
#include "svr/dds/node.h"
#include "svr/policy/teleop.h"

namespace svr::policy {

struct PolicyNodeConfig {
  std::string scenario_path;
  std::string driver = "expert";
  double rate_hz = 20;
  double route_command_rate_hz = 10;
  double announce_distance_m = 1.5;
  /// Without a fresh ego pose, brake (an explicit stand-still command) instead of sending
  /// nothing: the sim's clock then starts with the robot standing, so colocation can
  /// initialise and produce the first pose.
  bool hold_without_pose = false;
  std::string joystick_device = "/dev/input/js0";
  TeleopConfig teleop;  ///< axis and button mapping (defaults: a Logitech G29 with pedals)

  /// @throws svr::ConfigError naming file, key and line.
  static PolicyNodeConfig FromConfig(const ConfigNode& root);
  static PolicyNodeConfig LoadFile(const std::string& path);
};

struct PolicyRunStats {
  std::uint64_t commands_sent = 0;
  std::uint64_t ticks_without_pose = 0;  ///< control ticks skipped: no ego pose yet or stale
  std::string last_reason;
};

class PolicyNode {
 public:
  /// Loads the scenario's route, makes the driver, creates the endpoints.
  /// @throws svr::ConfigError, std::invalid_argument, DdsError.
  PolicyNode(dds::Node& node, const PolicyNodeConfig& config);
  ~PolicyNode();
  PolicyNode(const PolicyNode&) = delete;
  PolicyNode& operator=(const PolicyNode&) = delete;

  /// Drives until @p stop.
  void Run(const std::atomic<bool>& stop);
  PolicyRunStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::policy
