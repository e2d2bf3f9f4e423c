#pragma once

// Configuration of the colocation service: which method runs, how poses are published, where
// the initial virtual pose comes from, and the filter's ColocationConfig. A plain struct with
// in-class defaults and one loader from YAML (svr::ConfigNode, strict); the node only reads it.
//
// Config file (deploy/config/colocation.yaml; every key optional, unknown keys rejected):
//
//   node:
//     method: lis                 # lis (drift term) | lio (plain LIO, transform held) |
//                                 # lio_gicp (LIO + periodic GICP of the scan to the twin's map)
//     publish_at_imu_rate: true   # false: poses only at scan updates (the "low-rate" baseline)
//     initial_pose: scenario      # scenario: the ego's start in the twin | config:
//                                 # colocation.initialisation.virtual_pose
//     scenario: ../scenarios/cut_in.yaml   # relative to this file
//   colocation: {...}             # ColocationConfig::FromConfig

#include <string>

#include "svr/base/config.h"
#include "svr/colocation/colocation.h"

namespace svr::colocation {

struct ColocationNodeConfig {
  std::string method = "lis";  ///< lis | lio | lio_gicp
  bool publish_at_imu_rate = true;
  bool initial_pose_from_scenario = true;  ///< false: colocation.initial_X_virtual_base as configured
  std::string scenario_path;  ///< absolute, or relative to the working directory; "" = none given
  ColocationConfig colocation;

  /// Reads @p root (see the file comment); absent keys keep the defaults above. Calls
  /// RejectUnknownKeys() on @p root, then applies the method to the filter's config
  /// (drift_term only for lis; the map-alignment baseline only for lio_gicp, gicp unless the
  /// file enables another) and calls its Validate().
  /// @throws svr::ConfigError naming file, key and line for an unknown key, a value of the
  ///   wrong type, an unknown method or initial_pose, initial_pose scenario without a
  ///   scenario file, what ColocationConfig::FromConfig throws, or what Validate() refuses
  ///   (with its message).
  static ColocationNodeConfig FromConfig(const ConfigNode& root);
  /// FromConfig(ConfigNode::LoadFile(path)). @throws svr::ConfigError as those.
  static ColocationNodeConfig LoadFile(const std::string& path);
};

}  // namespace svr::colocation
