#pragma once

// Configuration of the virtual world service: a plain struct with in-class defaults, one
// loader from YAML (svr::ConfigNode, strict) and one Validate(). A unit test builds it by hand.
//
// YAML (every key optional except scenario; units in the key names):
//
//   scenario: ../scenarios/cut_in.yaml   # relative to this file's directory
//   tick_rate_hz: 50
//   ego: {length_m: 0.322, width_m: 0.22, height_m: 0.251, footprint_center_offset_m: 0.1}
//   lidar:
//     enabled: true
//     preset: spinning16                 # or planar2d (LidarConfig presets)
//     mount: {x_m: 0.05, y_m: 0, z_m: 0.2, yaw_deg: 0}   # X_base_lidar
//     horizontal_samples: 1800           # overrides of the preset
//     rate_hz: 20
//     min_range_m: 0.5
//     max_range_m: 100
//     threads: 0                         # 0 = all cores
//   camera:
//     enabled: true
//     width: 320                         # intrinsics default to the real camera's
//     height: 240                        # (sim::CameraConfig's defaults)
//     fx: 277.128
//     fy: 277.128
//     cx: 159.5
//     cy: 119.5
//     mount: {x_m: 0.12, y_m: 0, z_m: 0.16, pitch_down_deg: 8.6}  # X_base_camera, looking forward
//     near_m: 0.05
//     far_m: 100
//     shadows: true
//     threads: 0
//     overscan_px: 32                    # rendered margin beyond the real camera's image
//   static_map: {density_m: 0.02, max_points: 2000000, viewpoint_spacing_m: 1.0,
//                viewpoint_height_m: 0.2, nominal_range_m: 4.0, max_range_m: 15.0,
//                min_elevation_deg: -60, max_elevation_deg: 40,
//                max_rays_per_viewpoint: 400000, threads: 0}
//   pose_buffer: {extrapolation_horizon_s: 0.1, history_s: 2.0, max_samples: 1000}
//   passthrough:
//     rate_hz: 0                         # 0 = every sample
//     position_noise_m: 0
//     yaw_noise_deg: 0
//     latency_s: 0
//     seed: 1
//     X_virtual_physical: {x_m: 0, y_m: 0, yaw_deg: 0}   # p_V = X_virtual_physical * p_P
//     # or: X_virtual_physical_matrix: [16 numbers, row-major 4x4]
//
// The lidar is rendered noise-free whatever the preset says (range noise and dropout are
// zeroed: the virtual lidar is the drift term's ground truth).

#include <string>

#include "svr/base/config.h"
#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"
#include "svr/vehicle/bicycle.h"
#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/virtual_world/pose_buffer.h"
#include "svr/virtual_world/static_map_sampler.h"

namespace svr::virtual_world {

struct VirtualWorldConfig {
  /// The scenario file; its `world` is the twin (its `physical` perturbation is not used).
  std::string scenario_path;
  double tick_rate_hz = 50;  ///< Hz, in (0, 1000]: the node's Step rate

  /// The ego's body for collision checks (footprint) and TTC; defaults: the LIMO.
  vehicle::VehicleParams ego;

  bool lidar_enabled = true;
  /// The real lidar's configuration; the virtual one renders it without noise or dropout.
  sim::LidarConfig lidar = DefaultLidar();
  bool camera_enabled = true;
  /// The real camera's intrinsics and mount (default: sim::RobotCamera(), the real one).
  sim::CameraConfig camera = DefaultCamera();
  /// px, [0, 512]: the virtual camera renders this margin beyond the real camera's image on
  /// every side (same focal lengths, principal point moved by it), so that synthesis has the
  /// whole of an object the real camera sees at its image border after registration shifts
  /// the virtual image by colocation's parallax (docs/synthesis.md, "Overscan").
  int camera_overscan_px = 32;

  StaticMapConfig static_map;
  PoseBufferConfig pose_buffer;
  PassthroughConfig passthrough;

  /// sim::RobotLidar(): the real robot's lidar.
  static sim::LidarConfig DefaultLidar();
  /// sim::RobotCamera(): the real robot's camera.
  static sim::CameraConfig DefaultCamera();
  /// What the virtual camera renders: camera grown by camera_overscan_px on every side.
  sim::CameraConfig VirtualCamera() const;

  /// Checks every field and derived value (the sub-configs' own Validate()s included).
  /// @throws svr::ConfigError naming the field, its value and the requirement.
  void Validate() const;

  /// Reads @p node (see the file comment); relative paths are resolved against the directory
  /// of @p node.Origin(). Calls RejectUnknownKeys() on @p node and Validate().
  /// @throws svr::ConfigError naming file, key, line and reason for a missing scenario, an
  ///   unknown key, a value of the wrong type or out of range, an unknown lidar preset, or
  ///   both forms of X_virtual_physical at once.
  static VirtualWorldConfig FromConfig(const ConfigNode& node);
};

/// ConfigNode::LoadFile(path) then FromConfig. @throws svr::ConfigError as FromConfig.
VirtualWorldConfig LoadVirtualWorldConfig(const std::string& path);

}  // namespace svr::virtual_world
