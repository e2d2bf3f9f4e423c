#pragma once

// The synthesis service's DDS side (DESIGN.md "DVSN"): real camera frames and the virtual
// world's renders of the same instants in, paired by stamp (ApproximateTimePairer), each pair
// through svr::synthesis::Synthesizer, and out the AR image (the real frame's header) and a
// SynthesisReport per AR frame. The latest drive status (applied steer) and speed feed MAAF.
//
// The matcher may be slower than the camera: pairs go to one worker through a slot that holds
// only the newest, so a pair superseded while the worker is busy is counted (skipped_busy)
// and never composited late. A frame without a virtual partner within pairing.max_offset_s is
// counted (unpaired_real) and not composited.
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
//     camera: {width: 320, height: 240, fx: 228.5, fy: 228.5, cx: 159.5, cy: 119.5}
//     motion_filter: {horizon_steps, step_s, min_lookahead_m, start_ahead_m, wheelbase_m,
//                     roi_area_fraction, roi_aspect, max_shear_rad}
//     transform: {reprojection_threshold_px, min_inliers, max_fallback_age_frames}
//     compositor: {feather_px, match_exposure}

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "svr/base/config.h"
#include "svr/dds/node.h"
#include "svr/synthesis/frame_pairer.h"
#include "svr/synthesis/synthesizer.h"

namespace svr::synthesis {

enum class SpeedSource { kVirtualOdom, kWheelOdom };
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
  int save_every = 50;              ///< >= 1, with save_dir

  /// @throws svr::ConfigError naming file, key and line.
  static SynthesisNodeConfig FromConfig(const ConfigNode& root);
  static SynthesisNodeConfig LoadFile(const std::string& path);
};

/// Counters since start (also in every SynthesisReport).
struct SynthesisRunStats {
  PairingCounts pairing;
  std::uint64_t composited = 0;      ///< AR images published
  std::uint64_t skipped_busy = 0;    ///< pairs superseded by a newer one while the worker was busy
  std::uint64_t rejected_input = 0;  ///< frames with a wrong encoding or size, dropped
  std::uint64_t failed = 0;          ///< pairs the core threw on
  std::uint64_t fallbacks = 0;       ///< AR frames composited with a fallback transform
  std::uint64_t saved = 0;           ///< AR frames written to save_dir (with their real frames)
  double mean_total_ms = 0;          ///< of the composited frames
};

class SynthesisNode {
 public:
  /// Creates every endpoint and the worker thread, and config.save_dir if it is set.
  /// @throws std::invalid_argument for save_every < 1 with a save_dir, or a save_dir that
  ///         cannot be created (naming it); DdsError.
  SynthesisNode(dds::Node& node, const SynthesisNodeConfig& config);
  ~SynthesisNode();
  SynthesisNode(const SynthesisNode&) = delete;
  SynthesisNode& operator=(const SynthesisNode&) = delete;

  /// Logs progress until @p stop (the work happens in the subscriptions and the worker).
  void Run(const std::atomic<bool>& stop);
  SynthesisRunStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::synthesis
