// svr_policy: drives the robot (expert, cruise or a human at a joystick) and plans the route's
// high-level commands.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <stdexcept>

#include "policy_node.h"
#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_policy: the driver of the robot and the route planner"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string scenario;
  std::string driver;
  bool wall_clock = false;
  app.add_option("--scenario", scenario, "scenario file: its route and cruise speed (overrides the config)");
  app.add_option("--driver", driver, "expert, cruise or teleop (overrides the config)");
  app.add_flag("--wall-clock", wall_clock, "use the system clock instead of /clock (a real robot)");
  bool hold_without_pose = false;
  app.add_flag("--hold-without-pose", hold_without_pose, "brake while there is no fresh ego pose (colocation runs)");
  CLI11_PARSE(app, argc, argv);
  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_policy", common.log_level);
    if (common.config_path.empty()) throw std::invalid_argument("--config is required (e.g. deploy/config/policy.yaml)");
    svr::policy::PolicyNodeConfig config = svr::policy::PolicyNodeConfig::LoadFile(common.config_path);
    if (!scenario.empty()) config.scenario_path = scenario;
    if (!driver.empty()) config.driver = driver;
    if (hold_without_pose) config.hold_without_pose = true;
    svr::dds::NodeOptions options;
    options.name = "svr_policy";
    options.use_sim_time = !wall_clock;
    svr::dds::Node node(options);
    svr::policy::PolicyNode policy(node, config);
    svr::RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) { policy.Run(stop); });
    const auto stats = policy.Stats();
    spdlog::info("stopped: {} drive commands sent, {} control ticks without a current pose", stats.commands_sent,
                 stats.ticks_without_pose);
    return 0;
  });
}
