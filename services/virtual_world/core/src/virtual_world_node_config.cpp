#include "svr/virtual_world/virtual_world_node_config.h"

#include <string>

namespace svr::virtual_world {

VirtualWorldNodeConfig VirtualWorldNodeConfig::FromConfig(const ConfigNode& root) {
  VirtualWorldNodeConfig config;
  config.world = VirtualWorldConfig::FromConfig(root.Child("virtual_world"));
  if (auto node = root.OptionalChild("node")) {
    const std::string ego_pose = node->Get<std::string>("ego_pose", "passthrough");
    if (ego_pose == "passthrough") {
      config.ego_pose = EgoPoseSource::kPassthrough;
    } else if (ego_pose == "colocation") {
      config.ego_pose = EgoPoseSource::kColocation;
    } else {
      throw node->Error("ego_pose", "'" + ego_pose + "' is not a pose source: use passthrough or colocation");
    }
    const std::string calibration = node->Get<std::string>("passthrough_calibration", "ground_truth");
    if (calibration != "ground_truth" && calibration != "config") {
      throw node->Error("passthrough_calibration", "'" + calibration + "': use ground_truth or config");
    }
    config.calibration_from_ground_truth = calibration == "ground_truth";
    config.render_lidar = node->Get<bool>("render_lidar", config.render_lidar);
    config.render_camera = node->Get<bool>("render_camera", config.render_camera);
    config.publish_static_map = node->Get<bool>("publish_static_map", config.publish_static_map);
    config.exit_when_finished = node->Get<bool>("exit_when_finished", config.exit_when_finished);
    config.progress_period_s = node->GetInRange<double>("progress_period_s", 0.1, 3600.0, config.progress_period_s);
    config.min_progress_m = node->GetInRange<double>("min_progress_m", 0.0, 1e6, config.min_progress_m);
  }
  root.RejectUnknownKeys();
  config.render_lidar = config.render_lidar && config.world.lidar_enabled;
  config.render_camera = config.render_camera && config.world.camera_enabled;
  return config;
}

VirtualWorldNodeConfig VirtualWorldNodeConfig::LoadFile(const std::string& path) {
  return FromConfig(ConfigNode::LoadFile(path));
}

}  // namespace svr::virtual_world
