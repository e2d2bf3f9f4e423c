// svr_sensor_gateway: the robot's sensors on DDS (simulated, or a real robot's ROS 2 drivers)
// and the one place drive commands reach the vehicle.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <stdexcept>

#include "gateway_node.h"
#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_sensor_gateway: robot sensors on DDS and drive-command arbitration"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string scenario;
  double real_time_factor = -1;
  std::string mode;
  bool start_at_rest = false;
  app.add_option("--scenario", scenario, "sim source: drive this scenario's physical world (overrides the config)");
  svr::FiniteIn(app.add_option("--rtf", real_time_factor, "sim source: real-time factor (0 = as fast as possible)"),
                0, 1000);
  app.add_option("--mode", mode, "initial drive mode: manual, auto_expert, auto_policy");
  app.add_flag("--start-at-rest", start_at_rest, "sim source: the robot starts standing (for colocation's IMU initialisation)");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;

  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_sensor_gateway", common.log_level);
    if (common.config_path.empty()) {
      throw std::invalid_argument("--config is required (e.g. deploy/config/sensor_gateway.yaml)");
    }
    svr::gateway::GatewayConfig config = svr::gateway::GatewayConfig::LoadFile(common.config_path);
    if (!scenario.empty() && config.sim) {
      config.sim->scenario_path = scenario;
      config.sim->world_path.clear();
      config.sim->physical_path.clear();
    }
    if (real_time_factor >= 0 && config.sim) {
      config.sim->pacer.real_time_factor = real_time_factor;
      config.sim->pacer.Validate();
    }
    if (start_at_rest && config.sim) config.sim->start_at_rest = true;
    if (!mode.empty()) config.arbitration.initial_mode = svr::gateway::ParseDriveMode(mode);

    svr::dds::NodeOptions options;
    options.name = "svr_sensor_gateway";
    // The sim and replay sources are the clock; a ros2 gateway stamps with the system clock.
    svr::dds::Node node(options);
    svr::gateway::GatewayNode gateway(node, config);
    svr::RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) { gateway.Run(stop); });
    const auto stats = gateway.Stats();
    spdlog::info("stopped: {} drive commands received, {} rejected ({} of them stale), {} watchdog stops",
                 stats.commands_received, stats.commands_rejected, stats.commands_stale, stats.watchdog_trips);
    return 0;
  });
}
