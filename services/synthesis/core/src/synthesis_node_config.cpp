#include "svr/synthesis/synthesis_node_config.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "svr/synthesis/segmenter.h"

namespace svr::synthesis {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerHalfTurn = 180;
// Range ends that keep a value strictly inside its open interval.
constexpr double kMinMaxSteerRad = 1e-3;
constexpr double kMinActionAgeS = 1e-3;
constexpr double kMaxActionAgeS = 60;
constexpr int kMaxInstanceId = 65535;  // instance buffers are 16 bit
constexpr double kMinProgressPeriodS = 0.1;
constexpr double kMaxProgressPeriodS = 3600;
constexpr int kMaxImageSidePx = 16384;
constexpr double kMaxPairingOffsetS = 10;
constexpr int kMaxPendingFrames = 1000;
constexpr int kMaxObjectMatchMarginPx = 64;
// The LIMO's camera: 0.12 m ahead of and 0.16 m above the base, 8.594 deg (0.15 rad) down.
constexpr double kMountXM = 0.12;
constexpr double kMountYM = 0.0;
constexpr double kMountZM = 0.16;
constexpr double kMountPitchDownRad = 0.15;
constexpr double kMountPitchDownDeg = 8.594;
constexpr double kMaxMountPitchDeg = 89;

void ReadNode(const ConfigNode& node, SynthesisNodeConfig& config) {
  const std::string speed = node.Get<std::string>("speed_source", "virtual_odom");
  if (speed != "virtual_odom" && speed != "wheel_odom") {
    throw node.Error("speed_source", "'" + speed + "': use virtual_odom or wheel_odom");
  }
  config.speed_source = speed == "virtual_odom" ? SpeedSource::kVirtualOdom : SpeedSource::kWheelOdom;
  config.max_steer_rad =
      node.GetInRange<double>("max_steer_rad", kMinMaxSteerRad, kPi / 2 - kMinMaxSteerRad, config.max_steer_rad);
  config.action_max_age_s =
      node.GetInRange<double>("action_max_age_s", kMinActionAgeS, kMaxActionAgeS, config.action_max_age_s);
  const std::string objects = node.Get<std::string>("objects", "obstacles");
  if (objects != "obstacles" && objects != "min_instance") {
    throw node.Error("objects", "'" + objects + "': use obstacles or min_instance");
  }
  config.objects = objects == "obstacles" ? ObjectSource::kObstacles : ObjectSource::kMinInstance;
  config.min_instance = node.GetInRange<int>("min_instance", 1, kMaxInstanceId, config.min_instance);
  config.use_camera_info = node.Get<bool>("use_camera_info", config.use_camera_info);
  config.progress_period_s =
      node.GetInRange<double>("progress_period_s", kMinProgressPeriodS, kMaxProgressPeriodS, config.progress_period_s);
  if (auto mount = node.OptionalChild("camera_mount")) {
    config.synthesis.camera.X_base_camera = ForwardLookingCameraMount(
        mount->Get<double>("x", kMountXM), mount->Get<double>("y", kMountYM), mount->Get<double>("z", kMountZM),
        mount->GetInRange<double>("pitch_down_deg", -kMaxMountPitchDeg, kMaxMountPitchDeg, kMountPitchDownDeg) *
            kPi / kDegPerHalfTurn);
  }
}

void ReadPairing(const ConfigNode& pairing, PairingConfig& config) {
  config.max_offset_s = pairing.GetInRange<double>("max_offset_s", 0, kMaxPairingOffsetS, kDefaultMaxPairingOffsetS);
  const int default_max_pending = static_cast<int>(config.max_pending);
  config.max_pending =
      static_cast<std::size_t>(pairing.GetInRange<int>("max_pending", 1, kMaxPendingFrames, default_max_pending));
}

void ReadCameraMotion(const ConfigNode& m, CameraMotionConfig& c) {
  c.reprojection_threshold_px = m.Get<double>("reprojection_threshold_px", c.reprojection_threshold_px);
  c.min_inliers = m.Get<int>("min_inliers", c.min_inliers);
  c.max_depth_m = m.Get<double>("max_depth_m", c.max_depth_m);
  c.max_translation_m = m.Get<double>("max_translation_m", c.max_translation_m);
  c.max_rotation_rad = m.Get<double>("max_rotation_rad", c.max_rotation_rad);
  c.max_fallback_age_frames = m.Get<int>("max_fallback_age_frames", c.max_fallback_age_frames);
}

void ReadCamera(const ConfigNode& camera, MountedCamera& c) {
  c.width = camera.GetInRange<int>("width", 1, kMaxImageSidePx, c.width);
  c.height = camera.GetInRange<int>("height", 1, kMaxImageSidePx, c.height);
  c.fx = camera.Get<double>("fx", c.fx);
  c.fy = camera.Get<double>("fy", c.fy);
  c.cx = camera.Get<double>("cx", c.cx);
  c.cy = camera.Get<double>("cy", c.cy);
}

void ReadMotionFilter(const ConfigNode& m, MotionFilterConfig& f) {
  f.horizon_steps = m.Get<int>("horizon_steps", f.horizon_steps);
  f.step_s = m.Get<double>("step_s", f.step_s);
  f.min_lookahead_m = m.Get<double>("min_lookahead_m", f.min_lookahead_m);
  f.start_ahead_m = m.Get<double>("start_ahead_m", f.start_ahead_m);
  f.wheelbase_m = m.Get<double>("wheelbase_m", f.wheelbase_m);
  f.roi_area_fraction = m.Get<double>("roi_area_fraction", f.roi_area_fraction);
  f.roi_aspect = m.Get<double>("roi_aspect", f.roi_aspect);
  f.max_shear_rad = m.Get<double>("max_shear_rad", f.max_shear_rad);
}

void ReadTransform(const ConfigNode& t, TransformConfig& c) {
  for (auto [key, model] :
       {std::pair<const char*, TransformModel*>{"model", &c.model}, {"roi_model", &c.roi_model}}) {
    const std::string name = t.Get<std::string>(key, ToString(*model));
    try {
      *model = TransformModelFromString(name);
    } catch (const std::invalid_argument& e) {
      throw t.Error(key, e.what());
    }
  }
  c.reprojection_threshold_px = t.Get<double>("reprojection_threshold_px", c.reprojection_threshold_px);
  c.min_inliers = t.Get<int>("min_inliers", c.min_inliers);
  c.max_fallback_age_frames = t.Get<int>("max_fallback_age_frames", c.max_fallback_age_frames);
}

void ReadSynthesis(const ConfigNode& synthesis, SynthesisConfig& s) {
  const std::string matcher = synthesis.Get<std::string>("matcher", "nc");
  try {
    s.matcher.kind = MatcherKindFromString(matcher);
  } catch (const std::invalid_argument& e) {
    throw synthesis.Error("matcher", e.what());
  }
  s.use_motion_filter = synthesis.Get<bool>("use_motion_filter", s.use_motion_filter);
  s.exclude_object_matches = synthesis.Get<bool>("exclude_object_matches", s.exclude_object_matches);
  s.object_match_margin_px =
      synthesis.GetInRange<int>("object_match_margin_px", 0, kMaxObjectMatchMarginPx, s.object_match_margin_px);
  s.depth_warp = synthesis.Get<bool>("depth_warp", s.depth_warp);
  if (auto m = synthesis.OptionalChild("camera_motion")) ReadCameraMotion(*m, s.camera_motion);
  if (auto camera = synthesis.OptionalChild("camera")) ReadCamera(*camera, s.camera);
  if (auto m = synthesis.OptionalChild("motion_filter")) ReadMotionFilter(*m, s.motion_filter);
  if (auto t = synthesis.OptionalChild("transform")) ReadTransform(*t, s.transform);
  if (auto c = synthesis.OptionalChild("compositor")) {
    s.compositor.feather_px = c->Get<double>("feather_px", s.compositor.feather_px);
    s.compositor.match_exposure = c->Get<bool>("match_exposure", s.compositor.match_exposure);
  }
}

}  // namespace

Eigen::Isometry3d ForwardLookingCameraMount(double x_m, double y_m, double z_m, double pitch_down_rad) {
  const double c = std::cos(pitch_down_rad);
  const double s = std::sin(pitch_down_rad);
  Eigen::Matrix3d R_base_camera;
  R_base_camera.col(0) = Eigen::Vector3d(0, -1, 0);  // optical x = right
  R_base_camera.col(2) = Eigen::Vector3d(c, 0, -s);  // optical z = forward, tilted down
  R_base_camera.col(1) = R_base_camera.col(2).cross(R_base_camera.col(0));  // y = z x x (down)
  Eigen::Isometry3d X_base_camera = Eigen::Isometry3d::Identity();
  X_base_camera.linear() = R_base_camera;
  X_base_camera.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return X_base_camera;
}

Eigen::Isometry3d DefaultCameraMount() {
  return ForwardLookingCameraMount(kMountXM, kMountYM, kMountZM, kMountPitchDownRad);
}

SynthesisNodeConfig SynthesisNodeConfig::FromConfig(const ConfigNode& root) {
  SynthesisNodeConfig config;
  config.synthesis.camera.X_base_camera = DefaultCameraMount();
  if (auto node = root.OptionalChild("node")) ReadNode(*node, config);
  if (auto pairing = root.OptionalChild("pairing")) {
    ReadPairing(*pairing, config.pairing);
  } else {
    config.pairing.max_offset_s = kDefaultMaxPairingOffsetS;
  }
  if (auto synthesis = root.OptionalChild("synthesis")) ReadSynthesis(*synthesis, config.synthesis);
  root.RejectUnknownKeys();
  try {
    config.pairing.Validate();
    config.synthesis.Validate();
  } catch (const std::invalid_argument& e) {
    throw root.Error("", e.what());
  }
  return config;
}

SynthesisNodeConfig SynthesisNodeConfig::LoadFile(const std::string& path) {
  return FromConfig(ConfigNode::LoadFile(path));
}

std::string DescribeConfig(const SynthesisNodeConfig& config) {
  constexpr double kMsPerS = 1e3;
  std::ostringstream text;
  text << "synthesis: matcher " << ToString(config.synthesis.matcher.kind)
       << (config.synthesis.use_motion_filter ? " + MAAF" : "")
       << (config.synthesis.depth_warp ? " + depth warp (waits for /svr/virtual/camera/depth)" : "")
       << ", pairing within " << std::fixed << std::setprecision(0) << config.pairing.max_offset_s * kMsPerS
       << " ms, objects from "
       << (config.objects == ObjectSource::kObstacles ? "/svr/virtual/obstacles"
                                                      : "instances >= " + std::to_string(config.min_instance));
  return text.str();
}

std::vector<std::uint16_t> ObjectIdsFor(const SynthesisNodeConfig& config, const cv::Mat& virtual_instances,
                                        const std::vector<std::uint16_t>& obstacle_instances) {
  if (config.objects == ObjectSource::kObstacles) return obstacle_instances;
  return InstanceIdsAtLeast(virtual_instances, config.min_instance);
}

}  // namespace svr::synthesis
