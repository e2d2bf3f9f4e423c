#pragma once

// The one camera-intrinsics type of SVR: a pinhole camera of width x height pixels with ROS's
// "plumb_bob" distortion (sensor_msgs/CameraInfo D = [k1, k2, p1, p2, k3]). The sim's camera
// model (svr::sim::CameraConfig), synthesis (svr::synthesis::MountedCamera) and the CameraInfo
// conversions (svr/msgs/sensor_info.h) all are, or hold, this type. The optical frame C has
// z forward, x right, y down.

#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace svr::geometry {

struct CameraIntrinsics {
  int width = 0;   ///< px
  int height = 0;  ///< px
  double fx = 0;   ///< px
  double fy = 0;   ///< px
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
      throw std::invalid_argument("CameraIntrinsics::WithOverscan: margin_px must be >= 0, got " +
                                  std::to_string(margin_px));
    }
    CameraIntrinsics grown = *this;
    grown.width += 2 * margin_px;
    grown.height += 2 * margin_px;
    grown.cx += margin_px;
    grown.cy += margin_px;
    return grown;
  }

  /// The plumb-bob distortion of normalised image coordinates @p xy = (x / z, y / z) and, if
  /// @p J is given, its Jacobian d(x_d, y_d) / d(x, y).
  Eigen::Vector2d DistortNormalised(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const {
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Eigen::Vector2d d(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    if (J != nullptr) {
      const double dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r^2
      (*J)(0, 0) = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
      (*J)(0, 1) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
      (*J)(1, 0) = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
      (*J)(1, 1) = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
    }
    return d;
  }

  /// The (distorted) pixel of @p p_camera; precondition: p_camera.z() > 0.
  Eigen::Vector2d PixelOf(const Eigen::Vector3d& p_camera) const {
    const Eigen::Vector2d d = DistortNormalised(p_camera.head<2>() / p_camera.z());
    return {fx * d.x() + cx, fy * d.y() + cy};
  }
};

}  // namespace svr::geometry
