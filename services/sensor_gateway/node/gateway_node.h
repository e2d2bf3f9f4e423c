#pragma once

// The sensor gateway's DDS side: drive-command intake and arbitration, and one source of
// real sensor data (sim: the physical stand-in world; ros2: a real robot's driver topics;
// replay: a bag recorded from a robot).

#include <atomic>
#include <cstdint>
#include <memory>

#include "svr/dds/node.h"
#include "svr/gateway/gateway_config.h"

namespace svr::gateway {

/// What a run did, for the log and for tests.
struct GatewayRunStats {
  std::uint64_t commands_received = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t commands_stale = 0;     ///< of those, too old on arrival (late sender, stalled host)
  std::uint64_t watchdog_trips = 0;
  std::uint64_t relayed = 0;          ///< ros2 source: samples relayed robot -> SVR
  double achieved_real_time_factor = 0;  ///< sim source
  std::uint64_t pacer_overruns = 0;   ///< sim source
  double sim_time_s = 0;              ///< sim source: simulated time run
};

class GatewayNode {
 public:
  /// Loads the world (sim), creates every endpoint. @throws svr::ConfigError, DdsError.
  GatewayNode(dds::Node& node, const GatewayConfig& config);
  ~GatewayNode();
  GatewayNode(const GatewayNode&) = delete;
  GatewayNode& operator=(const GatewayNode&) = delete;

  /// Runs the source until @p stop becomes true. The sim source paces simulated time; the
  /// ros2 source relays on DDS threads and writes the arbitrated command at status_rate_hz.
  void Run(const std::atomic<bool>& stop);

  GatewayRunStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::gateway
