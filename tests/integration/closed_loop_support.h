// The three closed-loop services in one test process, each with its own participant on a
// private domain, configured from the shipped deploy/config files.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "gateway_node.h"
#include "policy_node.h"
#include "svr/dds/node.h"
#include "test_domain.h"
#include "virtual_world_node.h"

namespace svr::testing {

struct ClosedLoopOptions {
  std::string scenario;            ///< path
  std::string driver = "expert";
  double real_time_factor = 4.0;   ///< sensors off: the loop is cheap, run it faster than real time
  bool sensors = false;            ///< lidar and camera in the gateway and virtual world
};

inline std::string ShippedPath(const std::string& relative) { return std::string(SVR_SOURCE_DIR) + "/" + relative; }

/// Starts gateway (sim), virtual world (passthrough) and policy; Run() blocks until the
/// virtual world says the scenario is over and returns its summary. Call UsePrivateDomain()
/// first (observers of the run join the same domain).
class ClosedLoop {
 public:
  explicit ClosedLoop(const ClosedLoopOptions& options) {
    gateway::GatewayConfig gateway_config =
        gateway::GatewayConfig::LoadFile(ShippedPath("deploy/config/sensor_gateway.yaml"));
    gateway_config.sim->scenario_path = options.scenario;
    gateway_config.sim->world_path.clear();
    gateway_config.sim->physical_path.clear();
    gateway_config.sim->pacer.real_time_factor = options.real_time_factor;
    gateway_config.sim->sim.lidar_enabled = options.sensors;
    gateway_config.sim->sim.camera.enabled = options.sensors;

    virtual_world::VirtualWorldNodeConfig world_config =
        virtual_world::VirtualWorldNodeConfig::LoadFile(ShippedPath("deploy/config/virtual_world.yaml"));
    world_config.world.scenario_path = options.scenario;
    world_config.render_lidar = options.sensors;
    world_config.render_camera = options.sensors;
    world_config.publish_static_map = options.sensors;
    world_config.exit_when_finished = true;

    policy::PolicyNodeConfig policy_config = policy::PolicyNodeConfig::LoadFile(ShippedPath("deploy/config/policy.yaml"));
    policy_config.scenario_path = options.scenario;
    policy_config.driver = options.driver;

    gateway_node_ = MakeNode("svr_sensor_gateway", false);
    world_node_ = MakeNode("svr_virtual_world", true);
    policy_node_ = MakeNode("svr_policy", true);
    gateway_ = std::make_unique<gateway::GatewayNode>(*gateway_node_, gateway_config);
    world_ = std::make_unique<virtual_world::VirtualWorldNode>(*world_node_, world_config);
    policy_ = std::make_unique<policy::PolicyNode>(*policy_node_, policy_config);
  }

  ~ClosedLoop() { Stop(); }

  /// Runs until the scenario is over; gateway and policy keep running until Stop().
  virtual_world::ScenarioSummary Run() {
    gateway_thread_ = std::thread([this] { gateway_->Run(stop_); });
    policy_thread_ = std::thread([this] { policy_->Run(stop_); });
    std::atomic<bool> never{false};
    world_->Run(never);  // returns when the scenario is over (exit_when_finished)
    return world_->Summary();
  }

  void Stop() {
    stop_ = true;
    if (gateway_thread_.joinable()) gateway_thread_.join();
    if (policy_thread_.joinable()) policy_thread_.join();
  }

  const gateway::GatewayNode& gateway() const { return *gateway_; }
  const policy::PolicyNode& policy() const { return *policy_; }

 private:
  static std::unique_ptr<dds::Node> MakeNode(const std::string& name, bool sim_time) {
    dds::NodeOptions options;
    options.name = name;
    options.use_sim_time = sim_time;
    return std::make_unique<dds::Node>(options);
  }

  std::unique_ptr<dds::Node> gateway_node_;
  std::unique_ptr<dds::Node> world_node_;
  std::unique_ptr<dds::Node> policy_node_;
  std::unique_ptr<gateway::GatewayNode> gateway_;
  std::unique_ptr<virtual_world::VirtualWorldNode> world_;
  std::unique_ptr<policy::PolicyNode> policy_;
  std::atomic<bool> stop_{false};
  std::thread gateway_thread_;
  std::thread policy_thread_;
};

}  // namespace svr::testing
