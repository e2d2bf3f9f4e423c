// svr_colocation: the drift-aware lidar-inertial synchronizer (LIS) that keeps the robot's
// twin where the robot really is in the virtual world.

#include <CLI/CLI.hpp>

#include <atomic>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include "colocation_node.h"
#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_colocation: real and virtual poses from lidar, IMU and the virtual world's surfaces"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string scenario, method;
  app.add_option("--scenario", scenario, "scenario file whose ego start is the initial virtual pose (overrides the config)");
  app.add_option("--method", method, "lis | lio | lio_gicp (overrides the config)");
  bool wall_clock = false;
  app.add_flag("--wall-clock", wall_clock, "use the system clock instead of /clock");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_colocation", common.log_level);
    if (common.config_path.empty()) throw std::invalid_argument("--config is required (e.g. deploy/config/colocation.yaml)");
    svr::ConfigNode root = svr::ConfigNode::LoadFile(common.config_path);
    svr::colocation::ColocationNodeConfig config = svr::colocation::ColocationNodeConfig::FromConfig(root);
    if (!scenario.empty() || !method.empty()) {
      // Re-read with the overrides applied, so the method's implications are validated once.
      std::string yaml = "node:\n";
      yaml += "  method: " + (method.empty() ? config.method : method) + "\n";
      yaml += std::string("  publish_at_imu_rate: ") + (config.publish_at_imu_rate ? "true" : "false") + "\n";
      yaml += "  initial_pose: scenario\n  scenario: \"" + (scenario.empty() ? config.scenario_path : scenario) + "\"\n";
      const svr::colocation::ColocationNodeConfig overrides =
          svr::colocation::ColocationNodeConfig::FromConfig(svr::ConfigNode::FromString(yaml, "command line"));
      const svr::colocation::ColocationConfig keep = config.colocation;
      config.method = overrides.method;
      config.scenario_path = overrides.scenario_path;
      config.initial_pose_from_scenario = true;
      config.colocation = keep;
      config.colocation.drift_term = config.method == "lis";
      config.colocation.map_alignment.method = config.method == "lio_gicp" ? "gicp" : "none";
    }
    svr::dds::NodeOptions options;
    options.name = "svr_colocation";
    options.use_sim_time = !wall_clock;
    svr::dds::Node node(options);
    svr::colocation::ColocationNode colocation(node, config);
    svr::RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) { colocation.Run(stop); });
    const svr::colocation::ColocationRunStats stats = colocation.Stats();
    std::cout << std::fixed << std::setprecision(2) << "| colocation | " << config.method << " |\n|---|---|\n| final state | " << stats.status
              << " |\n| scans processed / skipped | " << stats.scans_processed << " / " << stats.scans_skipped
              << " |\n| mean VR matching error | " << 100 * stats.mean_vr_matching_error_m << " cm over "
              << stats.virtual_scans_matched << " virtual scans |\n"
              << std::flush;
    return 0;
  });
}
