#pragma once

// The virtual world service's configuration file (deploy/config/virtual_world.yaml):
//
//   virtual_world: {...}           # VirtualWorldConfig (svr/virtual_world/virtual_world_config.h)
//   node:
//     ego_pose: passthrough        # passthrough (ground truth through a calibration) | colocation
//     passthrough_calibration: ground_truth   # ground_truth (the sim's true offset) | config
//     render_lidar: true           # render at each real scan's stamp
//     render_camera: true          # render at each real frame's stamp
//     publish_static_map: true     # sample and publish the twin's static surfaces at start
//     exit_when_finished: false    # Run() returns once the scenario is over
//     progress_period_s: 2         # scenario time between progress lines in the log
//     min_progress_m: 1.0          # route progress a run needs to pass (besides no collision,
//                                  # no road exit, no missed turn)

#include <string>

#include "svr/base/config.h"
#include "svr/virtual_world/virtual_world_config.h"

namespace svr::virtual_world {

enum class EgoPoseSource { kPassthrough, kColocation };

struct VirtualWorldNodeConfig {
  VirtualWorldConfig world;
  EgoPoseSource ego_pose = EgoPoseSource::kPassthrough;
  bool calibration_from_ground_truth = true;
  bool render_lidar = true;
  bool render_camera = true;
  bool publish_static_map = true;
  bool exit_when_finished = false;
  double progress_period_s = 2;
  double min_progress_m = 1.0;

  /// The file's whole tree; render_lidar and render_camera also need the sensor enabled in
  /// the `virtual_world:` section.
  /// @throws svr::ConfigError naming file, key and line (also for an unknown key).
  static VirtualWorldNodeConfig FromConfig(const ConfigNode& root);
  /// @throws svr::ConfigError for an unreadable file, or as FromConfig.
  static VirtualWorldNodeConfig LoadFile(const std::string& path);
};

}  // namespace svr::virtual_world
