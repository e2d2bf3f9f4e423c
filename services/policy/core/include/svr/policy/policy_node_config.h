#pragma once

// Configuration of the policy service: the scenario whose route is driven, the driver, the
// control and route-command rates, and the teleop mapping. A plain struct with in-class
// defaults and one loader from YAML (svr::ConfigNode, strict); the node only reads it.
//
// Config file (deploy/config/policy.yaml; only `scenario` is required, unknown keys rejected):
//
//   scenario: ../scenarios/cut_in.yaml   # the route and cruise speed (relative to this file)
//   driver: expert                       # expert | cruise (expert blind to obstacles and lights) | cil | teleop
//   rate_hz: 20                          # drive commands per second
//   route_command_rate_hz: 10
//   announce_distance_m: 1.5             # a turn is announced this far before its junction
//   hold_without_pose: false             # brake while there is no fresh ego pose (colocation runs)
//   teleop:                              # driver teleop only (svr/policy/teleop.h)
//     device: /dev/input/js0             # Linux joystick API
//     steer_axis: 0                      # and invert_steer, steer_gain, throttle_axis,
//     estop_button: 0                    # brake_axis, throttle/brake_released/_pressed,
//     mode_button: 1                     # mode_button (-1 = none)
//   cil:                                 # driver cil only (svr/policy/cil_policy.h)
//     model: ../../out/cil/policy.pt     # the trained network (relative to this file)
//     image_topic: /svr/ar/camera/image  # or /svr/real/camera/image
//     max_image_age_s: 0.25              # an older image is not driven on: brake

#include <cstdint>
#include <string>

#include "svr/base/config.h"
#include "svr/policy/teleop.h"

namespace svr::policy {

/// The camera topics the cil driver may read.
inline constexpr char kArImageTopic[] = "/svr/ar/camera/image";
inline constexpr char kRealImageTopic[] = "/svr/real/camera/image";

/// The learned driver's part of the file (section `cil`).
struct CilNodeConfig {
  /// The model archive (svr/cil/model_io.h), absolute or relative to the working directory;
  /// required with driver cil (here or by the node's --model).
  std::string model_path;
  std::string image_topic = kArImageTopic;  ///< kArImageTopic or kRealImageTopic
  double max_image_age_s = 0.25;            ///< s, (0, 10]: CilPolicyConfig::max_image_age_s
};

struct PolicyNodeConfig {
  std::string scenario_path;  ///< absolute, or relative to the working directory
  std::string driver = "expert";  ///< a PolicyNames() name, "cil" or "teleop"
  double rate_hz = 20;                ///< Hz, [1, 1000]
  double route_command_rate_hz = 10;  ///< Hz, [0.1, 1000]
  double announce_distance_m = 1.5;   ///< m, [0, 100]
  /// Without a fresh ego pose, brake (an explicit stand-still command) instead of sending
  /// nothing: the sim's clock then starts with the robot standing, so colocation can
  /// initialise and produce the first pose.
  bool hold_without_pose = false;
  std::string joystick_device = "/dev/input/js0";
  TeleopConfig teleop;  ///< axis and button mapping (defaults: a Logitech G29 with pedals)
  CilNodeConfig cil;    ///< the learned driver's model and camera

  /// The control timer's period: 1 / rate_hz, truncated to whole ns.
  std::int64_t ControlPeriodNs() const;
  /// The route command timer's period: 1 / route_command_rate_hz, truncated to whole ns.
  std::int64_t RouteCommandPeriodNs() const;

  /// Reads @p root (see the file comment); absent keys keep the defaults above, a relative
  /// scenario (and cil.model) is resolved against the file's folder. Validates the teleop
  /// mapping when the file has a teleop section, then calls RejectUnknownKeys() on @p root.
  /// @throws svr::ConfigError naming file, key and line for a missing scenario, an unknown
  ///   key, a value of the wrong type or out of range, an unknown driver (listing the known
  ///   ones), a cil.image_topic other than the two camera topics, or a teleop mapping TeleopConfig::Validate() refuses (at teleop.device, with
  ///   its message).
  static PolicyNodeConfig FromConfig(const ConfigNode& root);
  /// FromConfig(ConfigNode::LoadFile(path)). @throws svr::ConfigError as those.
  static PolicyNodeConfig LoadFile(const std::string& path);
};

}  // namespace svr::policy
