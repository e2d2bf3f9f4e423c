#include "svr/synthesis/motion_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::synthesis {
namespace {

constexpr double kMinDepthM = 0.01;  // in front of the camera

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

std::optional<cv::Point2f> MountedCamera::Project(const Eigen::Vector3d& p) const {
  if (!(p.z() > kMinDepthM)) return std::nullopt;
  const Eigen::Vector2d pixel = PixelOf(p);  // plumb-bob, as svr/sim/camera.h renders it
  return cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
}

void MountedCamera::Validate() const {
  const std::string where = "MountedCamera";
  if (width < 1) Fail(where, "width must be >= 1, got " + std::to_string(width));
  if (height < 1) Fail(where, "height must be >= 1, got " + std::to_string(height));
  if (!(Finite(fx) && fx > 0)) Fail(where, "fx must be finite and > 0, got " + std::to_string(fx));
  if (!(Finite(fy) && fy > 0)) Fail(where, "fy must be finite and > 0, got " + std::to_string(fy));
  for (const auto& [name, value] : {std::pair<const char*, double>{"cx", cx}, {"cy", cy},
                                    {"k1", k1}, {"k2", k2}, {"p1", p1}, {"p2", p2}, {"k3", k3}}) {
    if (!Finite(value)) Fail(where, std::string(name) + " must be finite, got " + std::to_string(value));
  }
  if (!X_base_camera.matrix().allFinite()) Fail(where, "X_base_camera must be finite");
}

void MotionFilterConfig::Validate() const {
  const std::string where = "MotionFilterConfig";
  if (horizon_steps < 1) Fail(where, "horizon_steps must be >= 1, got " + std::to_string(horizon_steps));
  if (!(Finite(step_s) && step_s > 0)) Fail(where, "step_s must be finite and > 0, got " + std::to_string(step_s));
  if (!(Finite(min_lookahead_m) && min_lookahead_m > 0)) {
    Fail(where, "min_lookahead_m must be finite and > 0, got " + std::to_string(min_lookahead_m));
  }
  if (!(Finite(start_ahead_m) && start_ahead_m >= 0)) {
    Fail(where, "start_ahead_m must be finite and >= 0, got " + std::to_string(start_ahead_m));
  }
  if (!(Finite(wheelbase_m) && wheelbase_m > 0)) {
    Fail(where, "wheelbase_m must be finite and > 0, got " + std::to_string(wheelbase_m));
  }
  if (!Finite(ground_z_in_base_m)) {
    Fail(where, "ground_z_in_base_m must be finite, got " + std::to_string(ground_z_in_base_m));
  }
  if (!(roi_area_fraction > 0 && roi_area_fraction <= 1)) {
    Fail(where, "roi_area_fraction must be in (0, 1], got " + std::to_string(roi_area_fraction));
  }
  if (!(Finite(roi_aspect) && roi_aspect > 0)) {
    Fail(where, "roi_aspect must be finite and > 0, got " + std::to_string(roi_aspect));
  }
  if (!(max_shear_rad >= 0 && max_shear_rad <= 1.4)) {
    Fail(where, "max_shear_rad must be in [0, 1.4], got " + std::to_string(max_shear_rad));
  }
}

bool MotionRoi::Contains(const cv::Point2f& g) const {
  // G g <= d for the parallelogram: |y - o_y| <= h / 2 and, with the sides leaning by
  // shear_rad (top to the right for shear > 0, image y pointing down),
  // |(x - o_x) + (y - o_y) tan(shear)| <= w / 2.
  const double dy = g.y - center.y;
  const double dx = g.x - center.x;
  return std::abs(dy) <= height_px / 2 && std::abs(dx + dy * std::tan(shear_rad)) <= width_px / 2;
}

std::vector<Eigen::Vector3d> PredictPath(const std::vector<DriveAction>& actions,
                                         const MotionFilterConfig& config) {
  const std::string where = "PredictPath";
  config.Validate();
  if (actions.empty()) Fail(where, "needs at least one action (the latest one)");
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (!Finite(actions[i].speed_mps) || !Finite(actions[i].steer_rad) ||
        std::abs(actions[i].steer_rad) >= M_PI / 2) {
      Fail(where, "action " + std::to_string(i) + " must have a finite speed and |steer| < pi/2, got speed " +
                      std::to_string(actions[i].speed_mps) + ", steer " + std::to_string(actions[i].steer_rad));
    }
  }
  // Distance of each step: the actions' speeds, raised together so that the whole horizon
  // covers at least min_lookahead_m (the camera needs a stretch of road to look at even when
  // the vehicle is slow or stopped). Reversing is not looked at: the camera faces forward.
  const auto action_at = [&](int h) {
    return actions[std::min<std::size_t>(static_cast<std::size_t>(h), actions.size() - 1)];
  };
  double planned_m = 0;
  for (int h = 0; h < config.horizon_steps; ++h) {
    planned_m += std::max(0.0, action_at(h).speed_mps) * config.step_s;
  }
  const double uniform_step_m = config.min_lookahead_m / config.horizon_steps;
  std::vector<Eigen::Vector3d> states;
  states.reserve(static_cast<std::size_t>(config.horizon_steps));
  // s_{t+0} starts start_ahead_m along the current heading, where the camera sees the ground.
  Eigen::Vector3d s(config.start_ahead_m, 0, 0);
  for (int h = 0; h < config.horizon_steps; ++h) {
    states.push_back(s);
    const double step_m = planned_m >= config.min_lookahead_m
                              ? std::max(0.0, action_at(h).speed_mps) * config.step_s
                              : uniform_step_m;
    // Exact arc of the kinematic bicycle: curvature tan(steer) / L (svr/vehicle/bicycle.h).
    const double curvature = std::tan(action_at(h).steer_rad) / config.wheelbase_m;
    const double dyaw = curvature * step_m;
    if (std::abs(dyaw) < 1e-9) {
      s.x() += step_m * std::cos(s.z());
      s.y() += step_m * std::sin(s.z());
    } else {
      s.x() += (std::sin(s.z() + dyaw) - std::sin(s.z())) / curvature;
      s.y() += (std::cos(s.z()) - std::cos(s.z() + dyaw)) / curvature;
    }
    s.z() += dyaw;
  }
  return states;
}

std::optional<MotionRoi> ComputeMotionRoi(const std::vector<DriveAction>& actions,
                                          const MountedCamera& camera,
                                          const MotionFilterConfig& config) {
  camera.Validate();
  const std::vector<Eigen::Vector3d> states = PredictPath(actions, config);
  const Eigen::Isometry3d X_camera_base = camera.X_base_camera.inverse();
  MotionRoi roi;
  for (const Eigen::Vector3d& s : states) {
    const Eigen::Vector3d p_base(s.x(), s.y(), config.ground_z_in_base_m);
    if (auto pixel = camera.Project(X_camera_base * p_base)) roi.projected_path.push_back(*pixel);
  }
  if (roi.projected_path.empty()) return std::nullopt;
  // The minimiser of (RoI): the mean of the projected states.
  cv::Point2f sum(0, 0);
  for (const cv::Point2f& p : roi.projected_path) sum += p;
  roi.center = sum * (1.0F / static_cast<float>(roi.projected_path.size()));
  // A path that leaves the image still pulls the centre; keep it on the image.
  roi.center.x = std::clamp(roi.center.x, 0.0F, static_cast<float>(camera.width - 1));
  roi.center.y = std::clamp(roi.center.y, 0.0F, static_cast<float>(camera.height - 1));
  const double area = config.roi_area_fraction * camera.width * camera.height;
  roi.height_px = std::sqrt(area / config.roi_aspect);
  roi.width_px = config.roi_aspect * roi.height_px;
  // The lean follows the projected path from its nearest point (lowest in the image) to its
  // farthest: straight ahead is vertical, a turn leans the sides towards it. The area of a
  // parallelogram with horizontal edges is width x height whatever the lean.
  if (roi.projected_path.size() >= 2) {
    const cv::Point2f d = roi.projected_path.back() - roi.projected_path.front();
    if (d.y < -1e-3F) {
      roi.shear_rad = std::clamp(std::atan2(static_cast<double>(d.x), -static_cast<double>(d.y)),
                                 -config.max_shear_rad, config.max_shear_rad);
    }
  }
  const double half_w = roi.width_px / 2;
  const double half_h = roi.height_px / 2;
  const double lean = half_h * std::tan(roi.shear_rad);  // x shift of the top edge's centre
  const auto corner = [&](double x, double y) {
    return cv::Point2f(static_cast<float>(roi.center.x + x), static_cast<float>(roi.center.y + y));
  };
  roi.corners = {corner(-half_w - lean, half_h), corner(half_w - lean, half_h),
                 corner(half_w + lean, -half_h), corner(-half_w + lean, -half_h)};
  return roi;
}

Correspondences KeepInsideRoi(const Correspondences& matches, const MotionRoi& roi) {
  Correspondences kept;
  kept.reserve(matches.size());
  for (const Correspondence& m : matches) {
    if (roi.Contains(m.real_px)) kept.push_back(m);
  }
  return kept;
}

}  // namespace svr::synthesis
