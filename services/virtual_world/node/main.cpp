// svr_virtual_world: the digital twin with the scenario's agents, its virtual sensors, and the
// scenario's outcome.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "virtual_world_node.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_virtual_world: the digital twin, its virtual sensors and the scenario"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string scenario;
  std::string summary_path;
  bool exit_when_finished = false;
  app.add_option("--scenario", scenario, "scenario file (overrides the config)");
  app.add_flag("--exit-when-finished", exit_when_finished, "exit once the scenario is over; exit code 3 if it failed");
  app.add_option("--summary", summary_path, "write the outcome as YAML to this file");
  std::string ego_pose;
  app.add_option("--ego-pose", ego_pose, "passthrough (ground truth) or colocation (overrides the config)")
      ->check(CLI::IsMember({"passthrough", "colocation"}));
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_virtual_world", common.log_level);
    if (common.config_path.empty()) {
      throw std::invalid_argument("--config is required (e.g. deploy/config/virtual_world.yaml)");
    }
    svr::virtual_world::VirtualWorldNodeConfig config =
        svr::virtual_world::VirtualWorldNodeConfig::LoadFile(common.config_path);
    if (!scenario.empty()) config.world.scenario_path = scenario;
    if (!ego_pose.empty()) {
      config.ego_pose = ego_pose == "colocation" ? svr::virtual_world::EgoPoseSource::kColocation
                                                 : svr::virtual_world::EgoPoseSource::kPassthrough;
    }
    config.exit_when_finished = config.exit_when_finished || exit_when_finished;
    svr::dds::NodeOptions options;
    options.name = "svr_virtual_world";
    options.use_sim_time = true;
    svr::dds::Node node(options);
    svr::virtual_world::VirtualWorldNode world(node, config);
    svr::RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) { world.Run(stop); });
    const svr::virtual_world::ScenarioSummary summary = world.Summary();
    std::cout << summary.ToTable() << std::flush;
    if (!summary_path.empty()) std::ofstream(summary_path) << summary.ToYaml();
    // 3: the scenario ran but did not pass (or did not reach its end).
    return exit_when_finished && (!summary.finished || !summary.passed) ? 3 : 0;
  });
}
