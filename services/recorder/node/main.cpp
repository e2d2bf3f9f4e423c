// svr_recorder: records DDS topics into a rosbag2 (SQLite3) bag that ROS 2 tools read.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "recorder_node.h"
#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "svr/base/systemd_notify.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_recorder: record topics of the DDS domain into a rosbag2 SQLite bag"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string output;
  std::vector<std::string> topics;
  std::string regex;
  std::string exclude;
  bool all = false;
  app.add_option("-o,--output", output, "bag folder to create (must not exist)");
  app.add_option("topics", topics, "ROS 2 topic names to record");
  app.add_option("-e,--regex", regex, "record topics matching this regex");
  app.add_option("-x,--exclude", exclude, "do not record topics matching this regex");
  app.add_flag("-a,--all", all, "record every topic");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;

  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_recorder", common.log_level);
    svr::recorder::RecorderConfig config;
    if (!common.config_path.empty()) config = svr::recorder::RecorderConfig::FromConfig(svr::ConfigNode::LoadFile(common.config_path));
    if (!output.empty()) config.output = output;
    if (!topics.empty()) config.topics = topics;
    if (!regex.empty()) config.regex = regex;
    if (!exclude.empty()) config.exclude_regex = exclude;
    config.all = config.all || all;
    config.Validate();

    svr::dds::NodeOptions node_options;
    node_options.name = "svr_recorder";
    svr::dds::Node node(node_options);
    svr::recorder::RecorderNode recorder(node, config);
    // Its own loop (discovery polling), so it tells systemd itself what RunUntilShutdown
    // tells it for the other services: ready, alive at every pass, stopping.
    svr::systemd::Ready("recording to " + config.output);
    while (!shutdown.WaitFor(config.discovery_period)) {
      recorder.DiscoverTopics();
      recorder.ReportHealth();
      svr::systemd::WatchdogPing();
    }
    svr::systemd::Stopping("closing the bag");
    node.SetHealth(svr::dds::Health::kStopping, "closing the bag");
    recorder.Close();
    return 0;
  });
}
