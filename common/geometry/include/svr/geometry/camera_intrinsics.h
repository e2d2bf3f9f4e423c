#pragma once

// The one camera-intrinsics type of SVR: a pinhole camera of width x height pixels with ROS's
// "plumb_bob" distortion (sensor_msgs/CameraInfo D = [k1, k2, p1, p2, k3]). The sim's camera
// model, synthesis and the CameraInfo conversions all use it. The optical frame C has z
// forward, x right, y down.

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace svr::geometry {

struct CameraIntrinsics {
  int width = 0;   ///< px, >= 1
  int height = 0;  ///< px, >= 1
  double fx = 0;   ///< px, > 0
  double fy = 0;   ///< px, > 0
  double cx = 0;   ///< px, principal point
  double cy = 0;   ///< px
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;  ///< plumb-bob distortion

  /// Whether every distortion coefficient is zero (an ideal pinhole).
  bool undistorted() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }

  /// The same camera grown by @p margin_px on every side (an overscan render): the same focal
  /// lengths and distortion, the principal point moved by the margin, so the central width x
  /// height of the grown image is this camera's image.
  /// @throws std::invalid_argument if @p margin_px < 0.
  CameraIntrinsics WithOverscan(int margin_px) const {
    if (margin_px < 0) {
      throw std::invalid_argument("CameraIntrinsics::WithOverscan: margin_px must be >= 0 (got " +
                                  std::to_string(margin_px) + ")");
    }
    CameraIntrinsics grown = *this;
    grown.width += 2 * margin_px;
    grown.height += 2 * margin_px;
    grown.cx += margin_px;
    grown.cy += margin_px;
    return grown;
  }

  /// The ideal pinhole pixel of @p p_camera (distortion not applied); nullopt unless it is at
  /// least @p min_depth_m in front of the camera.
  std::optional<Eigen::Vector2d> ProjectPinhole(const Eigen::Vector3d& p_camera, double min_depth_m = 1e-2) const {
    if (!(p_camera.z() >= min_depth_m)) return std::nullopt;
    return Eigen::Vector2d(fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy);
  }

  /// @throws std::invalid_argument naming the first bad field and its value (sizes >= 1,
  ///   focal lengths > 0, every number finite).
  void Validate(const std::string& owner = "CameraIntrinsics") const {
    const auto fail = [&](const std::string& field, const std::string& rule, double value) {
      throw std::invalid_argument(owner + "." + field + " must be " + rule + " (got " + std::to_string(value) + ")");
    };
    if (width < 1) fail("width", ">= 1", width);
    if (height < 1) fail("height", ">= 1", height);
    if (!(std::isfinite(fx) && fx > 0)) fail("fx", "finite and > 0", fx);
    if (!(std::isfinite(fy) && fy > 0)) fail("fy", "finite and > 0", fy);
    if (!std::isfinite(cx)) fail("cx", "finite", cx);
    if (!std::isfinite(cy)) fail("cy", "finite", cy);
    const double distortion[] = {k1, k2, p1, p2, k3};
    const char* names[] = {"k1", "k2", "p1", "p2", "k3"};
    for (int i = 0; i < 5; ++i) {
      if (!std::isfinite(distortion[i])) fail(names[i], "finite", distortion[i]);
    }
  }
};

}  // namespace svr::geometry
