#pragma once

// The colocation service's DDS side: real IMU and lidar into the drift-aware filter
// (svr/colocation/colocation.h), the virtual world's static map and virtual scans into its
// virtual map, and out the real and virtual poses (IMU rate), the virtual<-real transform
// (also on /tf) and a status per scan.
//
// Config file (deploy/config/colocation.yaml):
//
//   node:
//     method: lis                 # lis (drift term) | lio (plain LIO, transform held) |
//                                 # lio_gicp (LIO + periodic GICP of the scan to the twin's map)
//     publish_at_imu_rate: true   # false: poses only at scan updates (the "low-rate" baseline)
//     initial_pose: scenario      # scenario: the ego's start in the twin | config:
//                                 # colocation.initialisation.virtual_pose
//     scenario: ../scenarios/cut_in.yaml
//   colocation: {...}             # ColocationConfig::FromConfig

#include <atomic>
#include <memory>
#include <string>

#include "svr/base/config.h"
#include "svr/colocation/colocation.h"
#include "svr/dds/node.h"

namespace svr::colocation {

struct ColocationNodeConfig {
  std::string method = "lis";
  bool publish_at_imu_rate = true;
  bool initial_pose_from_scenario = true;
  std::string scenario_path;
  ColocationConfig colocation;

  /// @throws svr::ConfigError naming file, key and line.
  static ColocationNodeConfig FromConfig(const ConfigNode& root);
  static ColocationNodeConfig LoadFile(const std::string& path);
};

struct ColocationRunStats {
  std::uint64_t imu = 0;
  std::uint64_t scans_processed = 0;
  std::uint64_t scans_skipped = 0;
  std::uint64_t virtual_scans_matched = 0;
  double mean_vr_matching_error_m = 0;  ///< over the matched virtual scans
  std::string status;
};

class ColocationNode {
 public:
  /// @throws svr::ConfigError, std::invalid_argument, DdsError.
  ColocationNode(dds::Node& node, const ColocationNodeConfig& config);
  ~ColocationNode();
  ColocationNode(const ColocationNode&) = delete;
  ColocationNode& operator=(const ColocationNode&) = delete;

  /// Logs progress until @p stop (the work happens in the subscriptions).
  void Run(const std::atomic<bool>& stop);
  ColocationRunStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::colocation
