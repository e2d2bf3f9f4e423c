#include "gateway_config.h"

#include <filesystem>

namespace svr::gateway {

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
  if (auto sim = root.OptionalChild("sim")) {
    config.wait_for_command_s = sim->GetInRange<double>("wait_for_command_s", 0.0, 3600.0, config.wait_for_command_s);
    if (config.source == SourceKind::kSim) config.sim = SimSourceConfig::FromConfig(*sim);
  } else if (config.source == SourceKind::kSim) {
    throw root.Error("sim", "source is sim but there is no sim section (at least `scenario` or `world`)");
  }
  if (auto replay = root.OptionalChild("replay")) {
    std::string bag = replay->Get<std::string>("bag", "");
    if (!bag.empty() && std::filesystem::path(bag).is_relative() && !root.Origin().empty()) {
      bag = (std::filesystem::path(root.Origin()).parent_path() / bag).lexically_normal().string();
    }
    config.replay.bag = bag;
    config.replay.rate = replay->GetInRange<double>("rate", 1e-3, 1e3, config.replay.rate);
    config.replay.start_offset_s = replay->GetInRange<double>("start_offset_s", 0.0, 1e9, 0.0);
    config.replay.loop = replay->Get<bool>("loop", false);
    config.replay.ground_truth = replay->Get<bool>("ground_truth", true);
    config.replay.realtime_priority = replay->GetInRange<int>("realtime_priority", 0, 99, config.replay.realtime_priority);
  }
  if (config.source == SourceKind::kReplay && config.replay.bag.empty()) {
    throw root.Error("replay", "source is replay but replay.bag names no bag");
  }
  if (auto ros2 = root.OptionalChild("ros2")) {
    config.ros2.scan = ros2->Get<std::string>("scan", "");
    const std::string output = ros2->Get<std::string>("command_output", "twist");
    if (output == "twist") {
      config.ros2.command_output = CommandOutput::kTwist;
    } else if (output == "ackermann") {
      config.ros2.command_output = CommandOutput::kAckermann;
    } else {
      throw ros2->Error("command_output", "'" + output + "' is not an output: use twist or ackermann");
    }
    if (!config.ros2.scan.empty() && !IsValidTopicName(config.ros2.scan)) {
      throw ros2->Error("scan", "'" + config.ros2.scan + "' is not an absolute ROS 2 topic name");
    }
    config.ros2.topics = Ros2TopicMap::FromConfig(*ros2);
  }
  root.RejectUnknownKeys();
  return config;
}

GatewayConfig GatewayConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

}  // namespace svr::gateway
