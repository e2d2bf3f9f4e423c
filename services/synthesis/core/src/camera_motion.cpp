#include "svr/synthesis/camera_motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "image_checks.h"

namespace svr::synthesis {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("CameraMotionConfig: " + what);
}

cv::Matx33d K(const MountedCamera& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

/// The 3-D point (virtual optical frame) of pixel (u, v) at depth z.
cv::Vec3d BackProject(const MountedCamera& c, double u, double v, double z) {
  return {(u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z};
}

/// Depth at the pixel nearest (u, v) when its 3 x 3 neighbourhood is inside the image, has a
/// depth everywhere and lies on one plane: on a plane the inverse depth is linear in the pixel,
/// so its second differences across the pixel vanish; at a depth edge they do not. Else 0.
float DepthOffEdges(const cv::Mat& depth, double u, double v, double max_edge_ratio) {
  const int x = static_cast<int>(std::lround(u));
  const int y = static_cast<int>(std::lround(v));
  if (x < 1 || y < 1 || x >= depth.cols - 1 || y >= depth.rows - 1) return 0;
  float inverse[3][3];
  for (int dy = -1; dy <= 1; ++dy) {
    const auto* row = depth.ptr<float>(y + dy);
    for (int dx = -1; dx <= 1; ++dx) {
      const float z = row[x + dx];
      if (!(z > 0) || !std::isfinite(z)) return 0;
      inverse[dy + 1][dx + 1] = 1.0F / z;
    }
  }
  const float centre = inverse[1][1];
  const float across_x = std::abs(inverse[1][0] + inverse[1][2] - 2 * centre);
  const float across_y = std::abs(inverse[0][1] + inverse[2][1] - 2 * centre);
  if (std::max(across_x, across_y) > static_cast<float>(max_edge_ratio) * centre) return 0;
  return depth.at<float>(y, x);
}

void RequireDepth(const cv::Mat& depth, const MountedCamera& virtual_camera, const std::string& where) {
  detail::RequireImage(depth, CV_32FC1, where, "virtual_depth");
  if (depth.cols != virtual_camera.width || depth.rows != virtual_camera.height) {
    throw std::invalid_argument(where + ": virtual_depth is " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + " but the virtual camera is " +
                                std::to_string(virtual_camera.width) + "x" +
                                std::to_string(virtual_camera.height));
  }
}

}  // namespace

void CameraMotionConfig::Validate() const {
  if (!(std::isfinite(reprojection_threshold_px) && reprojection_threshold_px > 0)) {
    Fail("reprojection_threshold_px must be finite and > 0, got " + std::to_string(reprojection_threshold_px));
  }
  if (max_iterations < 1) Fail("max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (!(confidence > 0 && confidence < 1)) Fail("confidence must be in (0, 1), got " + std::to_string(confidence));
  if (min_inliers < 6) Fail("min_inliers must be >= 6, got " + std::to_string(min_inliers));
  if (!(std::isfinite(max_depth_m) && max_depth_m > 0)) {
    Fail("max_depth_m must be finite and > 0, got " + std::to_string(max_depth_m));
  }
  if (!(std::isfinite(max_depth_edge_ratio) && max_depth_edge_ratio > 0)) {
    Fail("max_depth_edge_ratio must be finite and > 0, got " + std::to_string(max_depth_edge_ratio));
  }
  if (!(std::isfinite(max_translation_m) && max_translation_m > 0)) {
    Fail("max_translation_m must be finite and > 0, got " + std::to_string(max_translation_m));
  }
  if (!(std::isfinite(max_rotation_rad) && max_rotation_rad > 0)) {
    Fail("max_rotation_rad must be finite and > 0, got " + std::to_string(max_rotation_rad));
  }
  if (max_fallback_age_frames < 0) {
    Fail("max_fallback_age_frames must be >= 0, got " + std::to_string(max_fallback_age_frames));
  }
}

MountedCamera OverscanIntrinsics(const MountedCamera& real_camera, int overscan_px) {
  if (overscan_px < 0) {
    throw std::invalid_argument("OverscanIntrinsics: overscan_px must be >= 0, got " + std::to_string(overscan_px));
  }
  MountedCamera c = real_camera;
  static_cast<geometry::CameraIntrinsics&>(c) = real_camera.WithOverscan(overscan_px);
  return c;
}

CameraMotionEstimate EstimateCameraMotion(const Correspondences& matches, const cv::Mat& virtual_depth,
                                          const MountedCamera& virtual_camera,
                                          const MountedCamera& real_camera,
                                          const CameraMotionConfig& config) {
  config.Validate();
  RequireDepth(virtual_depth, virtual_camera, "EstimateCameraMotion");
  std::vector<cv::Point3d> object_points;
  std::vector<cv::Point2d> image_points;
  for (const Correspondence& m : matches) {
    const float z = DepthOffEdges(virtual_depth, m.virtual_px.x, m.virtual_px.y, config.max_depth_edge_ratio);
    if (!(z > 0) || z > config.max_depth_m) continue;
    const cv::Vec3d p = BackProject(virtual_camera, m.virtual_px.x, m.virtual_px.y, z);
    object_points.emplace_back(p[0], p[1], p[2]);
    image_points.emplace_back(m.real_px.x, m.real_px.y);
  }
  CameraMotionEstimate estimate;
  estimate.usable_matches = static_cast<int>(object_points.size());
  if (estimate.usable_matches < config.min_inliers) {
    estimate.rejection = TransformRejection::kTooFewMatches;
    return estimate;
  }
  // A minimal P3P solver: the points are mostly on the ground plane, where EPnP (the default
  // kernel) degrades. Then Levenberg-Marquardt on the inliers.
  cv::Mat rvec = cv::Mat::zeros(3, 1, CV_64F);
  cv::Mat tvec = cv::Mat::zeros(3, 1, CV_64F);
  std::vector<int> inliers;
  const cv::Matx33d K_real = K(real_camera);
  bool found = false;
  try {
    found = cv::solvePnPRansac(object_points, image_points, K_real, cv::noArray(), rvec, tvec, false,
                               config.max_iterations, static_cast<float>(config.reprojection_threshold_px),
                               config.confidence, inliers, cv::SOLVEPNP_AP3P);
  } catch (const cv::Exception&) {
    found = false;  // OpenCV throws on degenerate samples of some inputs
  }
  if (!found || inliers.empty()) {
    estimate.rejection = TransformRejection::kEstimationFailed;
    return estimate;
  }
  estimate.inliers = static_cast<int>(inliers.size());
  if (estimate.inliers < config.min_inliers) {
    estimate.rejection = TransformRejection::kTooFewInliers;
    return estimate;
  }
  std::vector<cv::Point3d> inlier_objects;
  std::vector<cv::Point2d> inlier_images;
  for (const int i : inliers) {
    inlier_objects.push_back(object_points[static_cast<std::size_t>(i)]);
    inlier_images.push_back(image_points[static_cast<std::size_t>(i)]);
  }
  cv::solvePnPRefineLM(inlier_objects, inlier_images, K_real, cv::noArray(), rvec, tvec);
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (!cv::checkRange(cv::Mat(R)) || !cv::checkRange(cv::Mat(t)) ||
      cv::norm(t) > config.max_translation_m || cv::norm(rvec) > config.max_rotation_rad) {
    estimate.rejection = TransformRejection::kExcessiveDistortion;
    return estimate;
  }
  estimate.motion.R_real_virtual = R;
  estimate.motion.t_real_virtual = t;
  estimate.accepted = true;
  estimate.rejection = TransformRejection::kAccepted;
  return estimate;
}

std::optional<cv::Matx33d> ObjectHomography(const CameraMotion& motion, const cv::Mat& object_mask,
                                            const cv::Mat& virtual_depth,
                                            const MountedCamera& virtual_camera,
                                            const MountedCamera& real_camera) {
  const std::string where = "ObjectHomography";
  RequireDepth(virtual_depth, virtual_camera, where);
  detail::RequireImage(object_mask, CV_8UC1, where, "object_mask");
  detail::RequireSameSize(object_mask, virtual_depth, where, "object_mask", "virtual_depth");
  const cv::Rect box = cv::boundingRect(object_mask);
  if (box.area() == 0) return std::nullopt;
  // A grid over the bounding box fine enough for ~200 samples on a filled box.
  constexpr double kSamples = 200;
  const int stride = std::max(1, static_cast<int>(std::sqrt(box.area() / kSamples)));
  std::vector<cv::Point2d> from;
  std::vector<cv::Point2d> to;
  for (int y = box.y; y < box.y + box.height; y += stride) {
    const auto* mask = object_mask.ptr<std::uint8_t>(y);
    const auto* depth = virtual_depth.ptr<float>(y);
    for (int x = box.x; x < box.x + box.width; x += stride) {
      const float z = depth[x];
      if (mask[x] == 0 || !(z > 0) || !std::isfinite(z)) continue;
      const cv::Vec3d q = motion.R_real_virtual * BackProject(virtual_camera, x, y, z) + motion.t_real_virtual;
      if (!(q[2] > 0.01)) continue;  // behind the real camera
      from.emplace_back(x, y);
      to.emplace_back(real_camera.fx * q[0] / q[2] + real_camera.cx, real_camera.fy * q[1] / q[2] + real_camera.cy);
    }
  }
  if (from.size() < 8) return std::nullopt;
  const cv::Mat H = cv::findHomography(from, to, 0);  // least squares: every sample is exact
  if (H.empty() || !cv::checkRange(H) || std::abs(cv::determinant(H)) < 1e-12) return std::nullopt;
  return cv::Matx33d(H);
}

double MedianObjectDepth(const cv::Mat& object_mask, const cv::Mat& virtual_depth) {
  std::vector<float> depths;
  for (int y = 0; y < object_mask.rows; ++y) {
    const auto* mask = object_mask.ptr<std::uint8_t>(y);
    const auto* depth = virtual_depth.ptr<float>(y);
    for (int x = 0; x < object_mask.cols; ++x) {
      if (mask[x] != 0 && depth[x] > 0 && std::isfinite(depth[x])) depths.push_back(depth[x]);
    }
  }
  if (depths.empty()) return 0;
  auto mid = depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2);
  std::nth_element(depths.begin(), mid, depths.end());
  return *mid;
}

}  // namespace svr::synthesis
