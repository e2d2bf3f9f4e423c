#include "svr/gateway/gateway_config.h"

#include <cmath>
#include <filesystem>

namespace svr::gateway {

std::vector<TopicRoute> Ros2SourceConfig::RelayedRoutes() const {
  std::vector<TopicRoute> routes;
  for (TopicRoute& route : topics.SensorRoutes()) {
    if (!scan.empty() && route.to == topics.svr_lidar_points) continue;  // the scan feeds it
    routes.push_back(std::move(route));
  }
  return routes;
}

Ros2SourceConfig Ros2SourceConfig::FromConfig(const ConfigNode& node) {
  Ros2SourceConfig config;
  config.scan = node.Get<std::string>("scan", "");
  const std::string output = node.Get<std::string>("command_output", "twist");
  if (output == "twist") {
    config.command_output = CommandOutput::kTwist;
  } else if (output == "ackermann") {
    config.command_output = CommandOutput::kAckermann;
  } else {
    throw node.Error("command_output", "'" + output + "' is not an output: use twist or ackermann");
  }
  if (!config.scan.empty() && !IsValidTopicName(config.scan)) {
    throw node.Error("scan", "'" + config.scan + "' is not an absolute ROS 2 topic name");
  }
  config.topics = Ros2TopicMap::FromConfig(node);
  return config;
}

ReplaySourceConfig ReplaySourceConfig::FromConfig(const ConfigNode& node) {
  ReplaySourceConfig config;
  std::string bag = node.Get<std::string>("bag", "");
  if (!bag.empty() && std::filesystem::path(bag).is_relative() && !node.Origin().empty()) {
    bag = (std::filesystem::path(node.Origin()).parent_path() / bag).lexically_normal().string();
  }
  config.bag = bag;
  config.rate = node.GetInRange<double>("rate", 1e-3, 1e3, config.rate);
  config.start_offset_s = node.GetInRange<double>("start_offset_s", 0.0, 1e9, config.start_offset_s);
  config.loop = node.Get<bool>("loop", config.loop);
  config.ground_truth = node.Get<bool>("ground_truth", config.ground_truth);
  config.realtime_priority = node.GetInRange<int>("realtime_priority", 0, 99, config.realtime_priority);
  return config;
}

Nanoseconds GatewayConfig::StatusPeriodNs() const {
  return static_cast<Nanoseconds>(std::llround(static_cast<double>(kNanosecondsPerSecond) / status_rate_hz));
}

GatewayConfig GatewayConfig::FromConfig(const ConfigNode& root) {
  GatewayConfig config;
  const std::string source = root.Get<std::string>("source", "sim");
  if (source == "sim") {
    config.source = SourceKind::kSim;
  } else if (source == "ros2") {
    config.source = SourceKind::kRos2;
  } else if (source == "replay") {
    config.source = SourceKind::kReplay;
  } else {
    throw root.Error("source", "'" + source + "' is not a source: use sim, ros2 or replay");
  }
  config.status_rate_hz = root.GetInRange<double>("status_rate_hz", 1.0, 1000.0, config.status_rate_hz);
  if (auto arbitration = root.OptionalChild("arbitration")) {
    config.arbitration = CommandArbiterConfig::FromConfig(*arbitration);
  }
  if (config.source == SourceKind::kSim) {
    const auto sim = root.OptionalChild("sim");
    if (!sim) throw root.Error("sim", "source is sim but there is no sim section (at least `scenario` or `world`)");
    // Read before SimSourceConfig::FromConfig, whose RejectUnknownKeys would not know it.
    config.wait_for_command_s = sim->GetInRange<double>("wait_for_command_s", 0.0, 3600.0, config.wait_for_command_s);
    config.sim = SimSourceConfig::FromConfig(*sim);
  } else {
    // Another source leaves a sim section unread (Has() accepts it without entering it): the
    // shipped file keeps it for switching back by changing `source` alone.
    (void)root.Has("sim");
  }
  if (auto replay = root.OptionalChild("replay")) config.replay = ReplaySourceConfig::FromConfig(*replay);
  if (config.source == SourceKind::kReplay && config.replay.bag.empty()) {
    throw root.Error("replay", "source is replay but replay.bag names no bag");
  }
  if (auto ros2 = root.OptionalChild("ros2")) config.ros2 = Ros2SourceConfig::FromConfig(*ros2);
  root.RejectUnknownKeys();
  return config;
}

GatewayConfig GatewayConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

}  // namespace svr::gateway
