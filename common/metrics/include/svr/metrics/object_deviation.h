#pragma once

// Object deviation (OD), the paper's |d1 - d2| / d1, as docs/synthesis.md defines it:
// landmarks k are the 8 corners of the object's box; g_k where the ground truth has them,
// s_k where the synthesized image has them (s_k = H v_k, v_k the corner in the virtual
// image); labelled points q_j are a fixed 4 x 3 grid of the real image. With
// d1_jk = |g_k - q_j| and d2_jk = |s_k - q_j|, OD = sum |d1_jk - d2_jk| / sum d1_jk.

#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::metrics {

/// The 8 corners of a box of @p size (length x, width y, height z) in its own frame: x and y
/// centred, z from @p z_bottom to @p z_bottom + size.z (0 for a frame on the ground, -size.z / 2
/// for a frame at the box centre, as svr_msgs/Obstacle has it).
inline std::array<Eigen::Vector3d, 8> BoxCorners(const Eigen::Vector3d& size, double z_bottom) {
  std::array<Eigen::Vector3d, 8> corners;
  int k = 0;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      for (double sz : {0.0, 1.0}) corners[k++] = {sx * size.x(), sy * size.y(), z_bottom + sz * size.z()};
    }
  }
  return corners;
}

/// Pixel of @p p_camera (ROS optical frame: z forward) through a pinhole; nullopt unless it is
/// at least 1 cm in front of the camera.
inline std::optional<Eigen::Vector2d> ProjectPinhole(const Eigen::Vector3d& p_camera, double fx, double fy, double cx,
                                                     double cy) {
  if (!(p_camera.z() > 0.01)) return std::nullopt;
  return Eigen::Vector2d(fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy);
}

/// p' ~ H p for a row-major 3x3 @p H; nullopt where p maps to infinity.
inline std::optional<Eigen::Vector2d> ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  if (!(std::abs(q.z()) > 1e-12)) return std::nullopt;
  return q.hnormalized();
}

/// OD of one object in a @p width x @p height image. @p truth and @p synthesized hold the
/// same landmarks in the same order. @throws std::invalid_argument if their sizes differ, are
/// empty or the image is empty.
inline double ObjectDeviation(const std::vector<Eigen::Vector2d>& truth, const std::vector<Eigen::Vector2d>& synthesized,
                              int width, int height) {
  if (truth.size() != synthesized.size() || truth.empty()) {
    throw std::invalid_argument("ObjectDeviation: " + std::to_string(truth.size()) + " true and " +
                                std::to_string(synthesized.size()) + " synthesized landmarks");
  }
  if (width <= 0 || height <= 0) throw std::invalid_argument("ObjectDeviation: empty image");
  double d1_sum = 0;
  double difference_sum = 0;
  for (int i = 1; i <= 4; ++i) {
    for (int j = 1; j <= 3; ++j) {
      const Eigen::Vector2d q(width * i / 5.0, height * j / 4.0);
      for (std::size_t k = 0; k < truth.size(); ++k) {
        const double d1 = (truth[k] - q).norm();
        d1_sum += d1;
        difference_sum += std::abs(d1 - (synthesized[k] - q).norm());
      }
    }
  }
  return d1_sum > 0 ? difference_sum / d1_sum : 0.0;
}

}  // namespace svr::metrics
