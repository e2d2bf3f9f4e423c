#pragma once

// The virtual world service's DDS side: feeds the twin (svr/virtual_world/virtual_world.h)
// the ego's virtual pose, ticks it on the node's clock, renders its sensors at the real
// sensors' stamps, and publishes obstacles, lights, collisions and the scenario state.
//
// Config: svr/virtual_world/virtual_world_node_config.h (in the core).

#include <atomic>
#include <memory>

#include "svr/dds/node.h"
#include "svr/virtual_world/scenario_summary.h"
#include "svr/virtual_world/virtual_world_node_config.h"

namespace svr::virtual_world {

class VirtualWorldNode {
 public:
  /// Loads the scenario and twin, creates every endpoint, publishes the static data.
  /// @throws svr::ConfigError, std::invalid_argument, DdsError.
  VirtualWorldNode(dds::Node& node, const VirtualWorldNodeConfig& config);
  ~VirtualWorldNode();
  VirtualWorldNode(const VirtualWorldNode&) = delete;
  VirtualWorldNode& operator=(const VirtualWorldNode&) = delete;

  /// Ticks and renders until @p stop, or, with exit_when_finished, until the scenario ends.
  void Run(const std::atomic<bool>& stop);

  /// The run so far (svr/virtual_world/scenario_summary.h).
  ScenarioSummary Summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::virtual_world
