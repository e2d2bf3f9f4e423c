#pragma once

// The policy service's DDS side: the driver (svr/policy/policy.h) at its control rate on the
// node's clock, and the route planner's high-level command. The config file is
// PolicyNodeConfig's (svr/policy/policy_node_config.h); what a control tick does is
// ControlState's (svr/policy/control_state.h); message conversions are in conversions.h.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "svr/dds/node.h"
#include "svr/policy/cil_policy.h"
#include "svr/policy/policy_node_config.h"

namespace svr::policy {

struct PolicyRunStats {
  std::uint64_t commands_sent = 0;
  std::uint64_t ticks_without_pose = 0;  ///< control ticks skipped: no ego pose yet or stale
  std::string last_reason;
  /// Driver cil: camera images taken, and dropped before the driver (each also a heartbeat
  /// counter "camera image <what>").
  std::uint64_t images_accepted = 0;
  std::uint64_t images_wrong_encoding = 0;  ///< not rgb8 / bgr8
  std::uint64_t images_malformed = 0;       ///< sizes, step or data inconsistent
  std::uint64_t images_wrong_size = 0;      ///< not the network's 320 x 240 (or empty)
  CilPolicyStats cil;                       ///< the driver's own counters and decide times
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
