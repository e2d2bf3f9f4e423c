// svr_policy: drives the robot (expert, cruise, the learned cil policy or a human at a
// joystick) and plans the route's high-level commands.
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
  app.add_option("--driver", driver, "expert, cruise, cil or teleop (overrides the config)");
  std::string model;
  std::string image_topic;
  app.add_option("--model", model, "driver cil: the model file (overrides cil.model)");
  app.add_option("--image-topic", image_topic,
                 "driver cil: /svr/ar/camera/image or /svr/real/camera/image (overrides cil.image_topic)");
  app.add_flag("--wall-clock", wall_clock, "use the system clock instead of /clock (a real robot)");
  bool hold_without_pose = false;
  app.add_flag("--hold-without-pose", hold_without_pose, "brake while there is no fresh ego pose (colocation runs)");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_policy", common.log_level);
    if (common.config_path.empty()) throw std::invalid_argument("--config is required (e.g. deploy/config/policy.yaml)");
    svr::policy::PolicyNodeConfig config = svr::policy::PolicyNodeConfig::LoadFile(common.config_path);
    if (!scenario.empty()) config.scenario_path = scenario;
    if (!driver.empty()) config.driver = driver;
    if (!model.empty()) config.cil.model_path = model;
    if (!image_topic.empty()) {
      if (image_topic != svr::policy::kArImageTopic && image_topic != svr::policy::kRealImageTopic) {
        throw std::invalid_argument("--image-topic '" + image_topic + "' is not a camera topic: use " +
                                    svr::policy::kArImageTopic + " or " + svr::policy::kRealImageTopic);
      }
      config.cil.image_topic = image_topic;
    }
    if (config.driver == "cil" && config.cil.model_path.empty()) {
      throw std::invalid_argument("driver cil needs a model: give --model FILE or cil.model in " + common.config_path);
    }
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
    if (config.driver == "cil") {
      spdlog::info("stopped: camera images {} accepted, dropped {} wrong encoding, {} malformed, {} wrong size", stats.images_accepted,
                   stats.images_wrong_encoding, stats.images_malformed, stats.images_wrong_size);
      spdlog::info("stopped: cil {} network decisions, braked {} without an image and {} on a stale one; decide p50 "
                   "{:.2f} ms, p99 {:.2f} ms, max {:.2f} ms", stats.cil.decisions, stats.cil.braked_no_image,
                   stats.cil.braked_stale_image, stats.cil.decide_p50_ms, stats.cil.decide_p99_ms, stats.cil.decide_max_ms);
    }
    return 0;
  });
}
