#pragma once

// The colocation service's DDS side: real IMU and lidar into the drift-aware filter
// (svr/colocation/colocation.h), the virtual world's static map and virtual scans into its
// virtual map, and out the real and virtual poses (IMU rate), the virtual<-real transform
// (also on /tf) and a status per scan. The config file is ColocationNodeConfig's
// (svr/colocation/colocation_node_config.h); message conversions are in conversions.h.

#include <atomic>
#include <memory>

#include "svr/colocation/colocation_node_config.h"
#include "svr/colocation/run_stats.h"
#include "svr/dds/node.h"

namespace svr::colocation {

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
