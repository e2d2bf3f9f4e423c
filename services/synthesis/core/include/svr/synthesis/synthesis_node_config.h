#pragma once

// Configuration of the synthesis service: a plain struct with in-class defaults and one loader
// from YAML (svr::ConfigNode, strict). A unit test builds it by hand; the node only reads it.
//
// Config file (deploy/config/synthesis.yaml; every key optional, unknown keys rejected):
//
//   node:
//     speed_source: virtual_odom   # virtual_odom (/svr/coloc/virtual_odom) | wheel_odom
//     max_steer_rad: 0.4084        # DriveStatus.steer (applied, [-1, 1]) times this = steer angle
//     action_max_age_s: 0.5        # older steer / speed: MAAF predicts from 0 (stopped, straight)
//     objects: obstacles           # obstacles: the instances /svr/virtual/obstacles lists |
//                                  # min_instance: every instance id >= min_instance
//     min_instance: 1
//     use_camera_info: true        # intrinsics from /svr/real/camera/camera_info when it comes
//     camera_mount: {x: 0.12, y: 0, z: 0.16, pitch_down_deg: 8.594}   # X_base_camera
//     progress_period_s: 5         # wall time between progress lines in the log
//   pairing: {max_offset_s: 0.033, max_pending: 8}
//   synthesis:
//     matcher: nc                  # none | sift_bf | kaze_bf | ecc | nc
//     use_motion_filter: true
//     exclude_object_matches: true
//     object_match_margin_px: 6
//     depth_warp: false
//     camera: {width: 320, height: 240, fx: 228.5, fy: 228.5, cx: 159.5, cy: 119.5}
//     motion_filter: {horizon_steps, step_s, min_lookahead_m, start_ahead_m, wheelbase_m,
//                     roi_area_fraction, roi_aspect, max_shear_rad}
//     transform: {model, roi_model, reprojection_threshold_px, min_inliers, max_fallback_age_frames}
//     camera_motion: {reprojection_threshold_px, min_inliers, max_depth_m, max_translation_m,
//                     max_rotation_rad, max_fallback_age_frames}
//     compositor: {feather_px, match_exposure}

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "svr/base/config.h"
#include "svr/synthesis/frame_pairer.h"
#include "svr/synthesis/synthesizer.h"

namespace svr::synthesis {

/// Where MAAF's speed comes from.
enum class SpeedSource { kVirtualOdom, kWheelOdom };
/// Which virtual instances are the objects to paste.
enum class ObjectSource { kObstacles, kMinInstance };

struct SynthesisNodeConfig {
  SynthesisConfig synthesis;
  PairingConfig pairing;
  SpeedSource speed_source = SpeedSource::kVirtualOdom;
  double max_steer_rad = 0.4084;    ///< rad, (0, pi/2): svr::vehicle::VehicleParams (LIMO)
  double action_max_age_s = 0.5;    ///< s, > 0
  ObjectSource objects = ObjectSource::kObstacles;
  int min_instance = 1;             ///< [1, 65535], with ObjectSource::kMinInstance
  bool use_camera_info = true;
  double progress_period_s = 5;     ///< s, > 0
  /// From the command line (--save-dir, --save-every), not the config file. When not empty,
  /// every save_every-th AR image and the real frame it was composited on are written into
  /// this folder (created if missing) as ar_<n>.png and real_<n>.png, n = the AR frame's number
  /// (from 1, six digits), after the AR image is published. For people to look at; datasets
  /// come from bags (`svr bag export`).
  std::string save_dir;
  int save_every = 50;              ///< >= 1, with save_dir (ArFrameSaver checks it)

  /// Reads @p root (see the file comment); keys that are absent keep the defaults above, except
  /// pairing.max_offset_s (kDefaultMaxPairingOffsetS) and the camera mount
  /// (DefaultCameraMount()). Calls RejectUnknownKeys() on @p root, then the pairing's and the
  /// synthesis's Validate().
  /// @throws svr::ConfigError naming file, key and line for an unknown key, a value of the
  ///   wrong type or out of range, an unknown speed source, object source, matcher or
  ///   transform model, or a value a Validate() refuses (with its message).
  static SynthesisNodeConfig FromConfig(const ConfigNode& root);
  /// FromConfig(ConfigNode::LoadFile(path)). @throws svr::ConfigError as those.
  static SynthesisNodeConfig LoadFile(const std::string& path);
};

/// What @p config runs, for the node's first log line: "synthesis: matcher nc + MAAF, pairing
/// within 33 ms, objects from /svr/virtual/obstacles" (+ depth warp, or "instances >= n").
std::string DescribeConfig(const SynthesisNodeConfig& config);

/// The instance ids to paste on one frame: @p obstacle_instances (the latest obstacle list)
/// with ObjectSource::kObstacles, else every id >= config.min_instance in @p virtual_instances
/// (InstanceIdsAtLeast). @throws as InstanceIdsAtLeast for an instance image it refuses.
std::vector<std::uint16_t> ObjectIdsFor(const SynthesisNodeConfig& config, const cv::Mat& virtual_instances,
                                        const std::vector<std::uint16_t>& obstacle_instances);

/// s: pairing.max_offset_s when the file does not set it, half the 15 Hz camera's period.
inline constexpr double kDefaultMaxPairingOffsetS = 0.033;

/// X_base_camera of a forward-looking camera @p pitch_down_rad below the horizon, its optical
/// centre at (@p x_m, @p y_m, @p z_m) in the base frame (optical z forward, x right, y down),
/// the mount svr::sim::CameraMountLookingForward builds for the simulated robot.
Eigen::Isometry3d ForwardLookingCameraMount(double x_m, double y_m, double z_m, double pitch_down_rad);

/// The LIMO's camera mount when the file gives none: 0.12 m ahead, 0.16 m up, 0.15 rad down.
Eigen::Isometry3d DefaultCameraMount();

}  // namespace svr::synthesis
