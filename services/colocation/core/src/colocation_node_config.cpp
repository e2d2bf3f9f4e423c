#include "svr/colocation/colocation_node_config.h"

#include <filesystem>
#include <optional>
#include <stdexcept>

namespace svr::colocation {

ColocationNodeConfig ColocationNodeConfig::FromConfig(const ConfigNode& root) {
  ColocationNodeConfig config;
  const std::optional<ConfigNode> colocation = root.OptionalChild("colocation");
  config.colocation = colocation ? ColocationConfig::FromConfig(*colocation) : ColocationConfig{};
  if (auto node = root.OptionalChild("node")) {
    config.method = node->Get<std::string>("method", config.method);
    if (config.method != "lis" && config.method != "lio" && config.method != "lio_gicp") {
      throw node->Error("method", "'" + config.method + "' is not a method: use lis, lio or lio_gicp");
    }
    config.publish_at_imu_rate = node->Get<bool>("publish_at_imu_rate", config.publish_at_imu_rate);
    const std::string initial = node->Get<std::string>("initial_pose", "scenario");
    if (initial != "scenario" && initial != "config") {
      throw node->Error("initial_pose", "'" + initial + "': use scenario or config");
    }
    config.initial_pose_from_scenario = initial == "scenario";
    std::string scenario = node->Get<std::string>("scenario", "");
    if (!scenario.empty() && std::filesystem::path(scenario).is_relative() && !root.Origin().empty()) {
      scenario = (std::filesystem::path(root.Origin()).parent_path() / scenario).lexically_normal().string();
    }
    config.scenario_path = scenario;
    if (config.initial_pose_from_scenario && config.scenario_path.empty()) {
      throw node->Error("scenario", "initial_pose: scenario needs the scenario file");
    }
  }
  root.RejectUnknownKeys();
  config.colocation.drift_term = config.method == "lis";
  if (config.method == "lio_gicp" && !config.colocation.map_alignment.enabled()) {
    config.colocation.map_alignment.method = "gicp";
  }
  if (config.method != "lio_gicp") config.colocation.map_alignment.method = "none";
  try {
    config.colocation.Validate();
  } catch (const std::invalid_argument& e) {
    throw root.Error("", e.what());
  }
  return config;
}

ColocationNodeConfig ColocationNodeConfig::LoadFile(const std::string& path) {
  return FromConfig(ConfigNode::LoadFile(path));
}

}  // namespace svr::colocation
