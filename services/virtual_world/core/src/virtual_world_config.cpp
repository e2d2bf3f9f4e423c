#include "svr/virtual_world/virtual_world_config.h"

#include "svr/sim/robot_sensors.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace svr::virtual_world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kNsPerS = 1e9;

std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * kNsPerS)); }

/// Runs a sub-config's Validate() and turns its std::invalid_argument into a ConfigError
/// about @p key of @p node, so the operator sees file and line.
template <class F>
void ValidateAt(const ConfigNode& node, const std::string& key, F&& validate) {
  try {
    validate();
  } catch (const std::invalid_argument& e) {
    throw node.Error(key, e.what());
  }
}

/// {x_m, y_m, z_m, yaw_deg}: a mount X_base_sensor as a translation and a yaw.
Eigen::Isometry3d ReadLidarMount(const ConfigNode& node, const Eigen::Isometry3d& current) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d t = current.translation();
  X.translation() = Eigen::Vector3d(node.GetInRange("x_m", -10.0, 10.0, t.x()), node.GetInRange("y_m", -10.0, 10.0, t.y()),
                                    node.GetInRange("z_m", -10.0, 10.0, t.z()));
  X.linear() = Eigen::AngleAxisd(node.GetInRange("yaw_deg", -180.0, 180.0, 0.0) * kDeg, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return X;
}

sim::LidarConfig ReadLidar(const ConfigNode& node, bool* enabled) {
  *enabled = node.Get("enabled", *enabled);
  sim::LidarConfig base = VirtualWorldConfig::DefaultLidar();
  const std::string preset = node.Get("preset", "spinning16");
  sim::LidarConfig config;
  if (preset == "spinning16") {
    config = base;  // the robot's own lidar is a Spinning16 (svr/sim/robot_sensors.h)
  } else if (preset == "planar2d") {
    config = sim::LidarConfig::Planar2D();
  } else {
    throw node.Error("preset", "must be 'spinning16' or 'planar2d', got '" + preset + "'");
  }
  config.X_base_lidar = base.X_base_lidar;
  if (auto mount = node.OptionalChild("mount")) config.X_base_lidar = ReadLidarMount(*mount, config.X_base_lidar);
  config.horizontal_samples = node.GetInRange("horizontal_samples", 1, 100000, config.horizontal_samples);
  config.rate_hz = node.GetInRange("rate_hz", 0.1, 100.0, config.rate_hz);
  config.min_range_m = node.GetInRange("min_range_m", 0.0, 1000.0, config.min_range_m);
  config.max_range_m = node.GetInRange("max_range_m", 0.0, 1000.0, config.max_range_m);
  config.threads = node.GetInRange("threads", 0, 256, config.threads);
  if (!(config.max_range_m > config.min_range_m)) {
    throw node.Error("max_range_m", "must exceed min_range_m (" + std::to_string(config.min_range_m) + "), got " +
                                        std::to_string(config.max_range_m));
  }
  return config;
}

sim::CameraConfig ReadCamera(const ConfigNode& node, bool* enabled, int* overscan_px) {
  *enabled = node.Get("enabled", *enabled);
  sim::CameraConfig c = VirtualWorldConfig::DefaultCamera();
  c.width = node.GetInRange("width", 1, 16384, c.width);
  c.height = node.GetInRange("height", 1, 16384, c.height);
  c.fx = node.GetInRange("fx", 1e-6, 1e6, c.fx);
  c.fy = node.GetInRange("fy", 1e-6, 1e6, c.fy);
  c.cx = node.GetInRange("cx", -1e6, 1e6, c.cx);
  c.cy = node.GetInRange("cy", -1e6, 1e6, c.cy);
  if (auto mount = node.OptionalChild("mount")) {
    const Eigen::Vector3d t = c.X_base_camera.translation();
    const Eigen::Vector3d p(mount->GetInRange("x_m", -10.0, 10.0, t.x()), mount->GetInRange("y_m", -10.0, 10.0, t.y()),
                            mount->GetInRange("z_m", -10.0, 10.0, t.z()));
    c.X_base_camera = sim::CameraMountLookingForward(p, mount->GetInRange("pitch_down_deg", -90.0, 90.0, 0.0) * kDeg);
  }
  c.near_m = node.GetInRange("near_m", 1e-6, 1e6, c.near_m);
  c.far_m = node.GetInRange("far_m", 1e-6, 1e6, c.far_m);
  c.shadows = node.Get("shadows", c.shadows);
  c.threads = node.GetInRange("threads", 0, 256, c.threads);
  *overscan_px = node.GetInRange("overscan_px", 0, 512, *overscan_px);
  if (!(c.far_m > c.near_m)) {
    throw node.Error("far_m", "must exceed near_m (" + std::to_string(c.near_m) + "), got " + std::to_string(c.far_m));
  }
  return c;
}

StaticMapConfig ReadStaticMap(const ConfigNode& node) {
  StaticMapConfig c;
  c.density_m = node.GetInRange("density_m", 1e-3, 10.0, c.density_m);
  c.max_points = static_cast<std::size_t>(
      node.GetInRange<std::int64_t>("max_points", 1, 1'000'000'000, static_cast<std::int64_t>(c.max_points)));
  c.viewpoint_spacing_m = node.GetInRange("viewpoint_spacing_m", 0.01, 1000.0, c.viewpoint_spacing_m);
  c.viewpoint_height_m = node.GetInRange("viewpoint_height_m", 0.001, 100.0, c.viewpoint_height_m);
  c.nominal_range_m = node.GetInRange("nominal_range_m", 0.01, 1000.0, c.nominal_range_m);
  c.max_range_m = node.GetInRange("max_range_m", 0.01, 1000.0, c.max_range_m);
  c.min_elevation_deg = node.GetInRange("min_elevation_deg", -90.0, 90.0, c.min_elevation_deg);
  c.max_elevation_deg = node.GetInRange("max_elevation_deg", -90.0, 90.0, c.max_elevation_deg);
  c.max_rays_per_viewpoint = static_cast<std::size_t>(node.GetInRange<std::int64_t>(
      "max_rays_per_viewpoint", 1, 100'000'000, static_cast<std::int64_t>(c.max_rays_per_viewpoint)));
  c.threads = node.GetInRange("threads", 0, 256, c.threads);
  ValidateAt(node, "", [&] { c.Validate(); });
  return c;
}

PoseBufferConfig ReadPoseBuffer(const ConfigNode& node) {
  PoseBufferConfig c;
  c.extrapolation_horizon_ns = SecondsToNs(
      node.GetInRange("extrapolation_horizon_s", 0.0, 10.0, static_cast<double>(c.extrapolation_horizon_ns) / kNsPerS));
  c.history_ns = SecondsToNs(node.GetInRange("history_s", 1e-3, 3600.0, static_cast<double>(c.history_ns) / kNsPerS));
  c.max_samples = static_cast<std::size_t>(
      node.GetInRange<std::int64_t>("max_samples", 2, 10'000'000, static_cast<std::int64_t>(c.max_samples)));
  return c;
}

PassthroughConfig ReadPassthrough(const ConfigNode& node) {
  PassthroughConfig c;
  c.output_rate_hz = node.GetInRange("rate_hz", 0.0, 10000.0, c.output_rate_hz);
  c.position_noise_sigma_m = node.GetInRange("position_noise_m", 0.0, 100.0, c.position_noise_sigma_m);
  c.yaw_noise_sigma_rad = node.GetInRange("yaw_noise_deg", 0.0, 180.0, 0.0) * kDeg;
  c.latency_ns = SecondsToNs(node.GetInRange("latency_s", 0.0, 60.0, 0.0));
  c.seed = node.Get("seed", c.seed);
  const bool planar = node.Has("X_virtual_physical");
  const bool matrix = node.Has("X_virtual_physical_matrix");
  if (planar && matrix) {
    throw node.Error("X_virtual_physical_matrix", "give either X_virtual_physical or X_virtual_physical_matrix, not both");
  }
  if (planar) {
    const ConfigNode X = node.Child("X_virtual_physical");
    c.X_virtual_physical = PlanarTransform(X.GetInRange("x_m", -1e6, 1e6, 0.0), X.GetInRange("y_m", -1e6, 1e6, 0.0),
                                           X.GetInRange("yaw_deg", -360.0, 360.0, 0.0) * kDeg);
  } else if (matrix) {
    const auto values = node.Get<std::vector<double>>("X_virtual_physical_matrix");
    if (values.size() != 16) {
      throw node.Error("X_virtual_physical_matrix",
                       "must have 16 numbers (a row-major 4x4), got " + std::to_string(values.size()));
    }
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      for (int col = 0; col < 4; ++col) M(r, col) = values[static_cast<std::size_t>(4 * r + col)];
    }
    if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12) || std::abs(M(3, 3) - 1) > 1e-12) {
      throw node.Error("X_virtual_physical_matrix", "the last row must be [0, 0, 0, 1]");
    }
    c.X_virtual_physical.matrix() = M;
  }
  ValidateAt(node, "", [&] { c.Validate(); });
  return c;
}

}  // namespace

// The virtual sensors are the real ones (svr/sim/robot_sensors.h), rendered noise-free.
sim::LidarConfig VirtualWorldConfig::DefaultLidar() { return sim::RobotLidar(); }

sim::CameraConfig VirtualWorldConfig::DefaultCamera() { return sim::RobotCamera(); }

void VirtualWorldConfig::Validate() const {
  auto wrap = [](const std::string& field, auto&& validate) {
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      throw ConfigError("VirtualWorldConfig." + field + ": " + e.what());
    }
  };
  if (scenario_path.empty()) throw ConfigError("VirtualWorldConfig.scenario_path: must name a scenario file, got ''");
  if (!(tick_rate_hz > 0 && tick_rate_hz <= 1000)) {
    throw ConfigError("VirtualWorldConfig.tick_rate_hz: must be in (0, 1000], got " + std::to_string(tick_rate_hz));
  }
  wrap("ego", [&] { ego.Validate(); });
  if (lidar_enabled) wrap("lidar", [&] { lidar.Validate(); });
  if (camera_enabled) wrap("camera", [&] { camera.Validate(); });
  if (camera_overscan_px < 0 || camera_overscan_px > 512) {
    throw ConfigError("VirtualWorldConfig.camera_overscan_px: must be in [0, 512], got " +
                      std::to_string(camera_overscan_px));
  }
  wrap("static_map", [&] { static_map.Validate(); });
  wrap("pose_buffer", [&] { pose_buffer.Validate(); });
  wrap("passthrough", [&] { passthrough.Validate(); });
}

sim::CameraConfig VirtualWorldConfig::VirtualCamera() const { return sim::WithOverscan(camera, camera_overscan_px); }

VirtualWorldConfig VirtualWorldConfig::FromConfig(const ConfigNode& node) {
  VirtualWorldConfig c;
  std::filesystem::path scenario = node.Get<std::string>("scenario");
  if (scenario.is_relative()) {
    scenario = std::filesystem::path(node.Origin()).parent_path() / scenario;
  }
  c.scenario_path = scenario.lexically_normal().string();
  c.tick_rate_hz = node.GetInRange("tick_rate_hz", 0.1, 1000.0, c.tick_rate_hz);
  if (auto ego = node.OptionalChild("ego")) {
    c.ego.length_m = ego->GetInRange("length_m", 0.01, 100.0, c.ego.length_m);
    c.ego.width_m = ego->GetInRange("width_m", 0.01, 100.0, c.ego.width_m);
    c.ego.height_m = ego->GetInRange("height_m", 0.01, 100.0, c.ego.height_m);
    c.ego.footprint_center_offset_m =
        ego->GetInRange("footprint_center_offset_m", -100.0, 100.0, c.ego.footprint_center_offset_m);
  }
  if (auto lidar = node.OptionalChild("lidar")) c.lidar = ReadLidar(*lidar, &c.lidar_enabled);
  if (auto camera = node.OptionalChild("camera")) {
    c.camera = ReadCamera(*camera, &c.camera_enabled, &c.camera_overscan_px);
    ValidateAt(*camera, "", [&] { c.camera.Validate(); });
  }
  if (auto lidar = node.OptionalChild("lidar")) ValidateAt(*lidar, "", [&] { c.lidar.Validate(); });
  if (auto map = node.OptionalChild("static_map")) c.static_map = ReadStaticMap(*map);
  if (auto buffer = node.OptionalChild("pose_buffer")) c.pose_buffer = ReadPoseBuffer(*buffer);
  if (auto passthrough = node.OptionalChild("passthrough")) c.passthrough = ReadPassthrough(*passthrough);
  node.RejectUnknownKeys();
  c.Validate();
  return c;
}

VirtualWorldConfig LoadVirtualWorldConfig(const std::string& path) {
  return VirtualWorldConfig::FromConfig(ConfigNode::LoadFile(path));
}

}  // namespace svr::virtual_world
