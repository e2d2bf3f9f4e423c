#include "svr/synthesis/robust_transform.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace svr::synthesis {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("TransformConfig: " + what);
}

cv::Point2d Apply(const cv::Matx33d& H, const cv::Point2d& p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

double Cross(const cv::Point2d& o, const cv::Point2d& a, const cv::Point2d& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

}  // namespace

void TransformConfig::Validate() const {
  if (!(std::isfinite(reprojection_threshold_px) && reprojection_threshold_px > 0)) {
    Fail("reprojection_threshold_px must be finite and > 0, got " +
         std::to_string(reprojection_threshold_px));
  }
  if (max_iterations < 1) Fail("max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (!(confidence > 0 && confidence < 1)) {
    Fail("confidence must be in (0, 1), got " + std::to_string(confidence));
  }
  if (min_inliers < 4) Fail("min_inliers must be >= 4, got " + std::to_string(min_inliers));
  if (!(max_condition > 1)) Fail("max_condition must be > 1, got " + std::to_string(max_condition));
  if (!(max_corner_shift_fraction > 0)) {
    Fail("max_corner_shift_fraction must be > 0, got " + std::to_string(max_corner_shift_fraction));
  }
  if (!(max_log_area_change > 0)) {
    Fail("max_log_area_change must be > 0, got " + std::to_string(max_log_area_change));
  }
  if (max_fallback_age_frames < 0) {
    Fail("max_fallback_age_frames must be >= 0, got " + std::to_string(max_fallback_age_frames));
  }
}

std::string ToString(TransformRejection rejection) {
  switch (rejection) {
    case TransformRejection::kAccepted: return "accepted";
    case TransformRejection::kTooFewMatches: return "too_few_matches";
    case TransformRejection::kEstimationFailed: return "estimation_failed";
    case TransformRejection::kTooFewInliers: return "too_few_inliers";
    case TransformRejection::kIllConditioned: return "ill_conditioned";
    case TransformRejection::kExcessiveDistortion: return "excessive_distortion";
  }
  return "unknown";
}

std::string ToString(TransformModel model) {
  switch (model) {
    case TransformModel::kHomography: return "homography";
    case TransformModel::kSimilarity: return "similarity";
  }
  return "unknown";
}

TransformModel TransformModelFromString(const std::string& name) {
  if (name == "homography") return TransformModel::kHomography;
  if (name == "similarity") return TransformModel::kSimilarity;
  throw std::invalid_argument("transform model must be homography or similarity, got '" + name + "'");
}

std::string ToString(TransformSource source) {
  switch (source) {
    case TransformSource::kEstimated: return "estimated";
    case TransformSource::kPreviousTransform: return "previous_transform";
    case TransformSource::kIdentity: return "identity";
    case TransformSource::kNotRequested: return "not_requested";
  }
  return "unknown";
}

bool IsFallback(TransformSource source) {
  return source == TransformSource::kPreviousTransform || source == TransformSource::kIdentity;
}

TransformEstimate EstimatePerspectiveTransform(const Correspondences& matches,
                                               cv::Size image_size,
                                               const TransformConfig& config) {
  return EstimatePerspectiveTransform(matches, image_size, config, config.model);
}

TransformEstimate EstimatePerspectiveTransform(const Correspondences& matches,
                                               cv::Size image_size,
                                               const TransformConfig& config,
                                               TransformModel model) {
  config.Validate();
  if (image_size.width < 1 || image_size.height < 1) {
    throw std::invalid_argument("EstimatePerspectiveTransform: image size must be positive, got " +
                                std::to_string(image_size.width) + "x" +
                                std::to_string(image_size.height));
  }
  TransformEstimate estimate;
  if (static_cast<int>(matches.size()) < config.min_inliers) {
    estimate.rejection = TransformRejection::kTooFewMatches;
    return estimate;
  }
  std::vector<cv::Point2f> virtual_px;
  std::vector<cv::Point2f> real_px;
  virtual_px.reserve(matches.size());
  real_px.reserve(matches.size());
  for (const Correspondence& m : matches) {
    virtual_px.push_back(m.virtual_px);
    real_px.push_back(m.real_px);
  }
  cv::Mat mask;
  cv::Mat H;
  try {
    if (model == TransformModel::kHomography) {
      H = cv::findHomography(virtual_px, real_px, cv::USAC_MAGSAC, config.reprojection_threshold_px,
                             mask, config.max_iterations, config.confidence);
    } else {
      constexpr int kRefineIterations = 10;  // Levenberg-Marquardt on the inliers
      const cv::Mat A = cv::estimateAffinePartial2D(virtual_px, real_px, mask, cv::RANSAC,
                                                    config.reprojection_threshold_px,
                                                    static_cast<std::size_t>(config.max_iterations),
                                                    config.confidence, kRefineIterations);
      if (!A.empty()) {
        H = cv::Mat::eye(3, 3, CV_64F);
        A.copyTo(H.rowRange(0, 2));
      }
    }
  } catch (const cv::Exception&) {
    H.release();  // degenerate sample sets make the estimators throw; treat it as no model
  }
  if (H.empty() || !cv::checkRange(H)) {
    estimate.rejection = TransformRejection::kEstimationFailed;
    return estimate;
  }
  estimate.H_real_virtual = cv::Matx33d(H);
  estimate.inlier_mask.assign(mask.begin<std::uint8_t>(), mask.end<std::uint8_t>());
  estimate.inliers = cv::countNonZero(mask);
  if (estimate.inliers < config.min_inliers) {
    estimate.rejection = TransformRejection::kTooFewInliers;
    return estimate;
  }
  // Condition in normalised coordinates: N maps the image to [-1, 1] about its centre, so a
  // pure shift of a few pixels is ~1 and only a degenerate warp grows large.
  const double half_w = image_size.width / 2.0;
  const double half_h = image_size.height / 2.0;
  const double s = std::max(half_w, half_h);
  const cv::Matx33d N(1 / s, 0, -half_w / s, 0, 1 / s, -half_h / s, 0, 0, 1);
  cv::Matx33d normalised = N * estimate.H_real_virtual * N.inv();
  normalised *= 1.0 / normalised(2, 2);
  cv::Vec3d singular;
  cv::SVD::compute(normalised, singular, cv::SVD::NO_UV);
  estimate.condition = singular[2] > 0 ? singular[0] / singular[2] : HUGE_VAL;
  if (!(estimate.condition <= config.max_condition)) {
    estimate.rejection = TransformRejection::kIllConditioned;
    return estimate;
  }
  // Bounded distortion: the warped image outline must stay convex with the same orientation
  // (no fold, no point at infinity in between), its corners near where they were, its area
  // near the image's.
  const double w = image_size.width - 1;
  const double h = image_size.height - 1;
  const std::array<cv::Point2d, 4> corners = {cv::Point2d(0, 0), cv::Point2d(w, 0),
                                              cv::Point2d(w, h), cv::Point2d(0, h)};
  std::array<cv::Point2d, 4> warped;
  for (std::size_t i = 0; i < 4; ++i) {
    const cv::Vec3d q = estimate.H_real_virtual * cv::Vec3d(corners[i].x, corners[i].y, 1);
    if (!(q[2] * estimate.H_real_virtual(2, 2) > 0)) {  // a corner crossed the horizon
      estimate.rejection = TransformRejection::kExcessiveDistortion;
      return estimate;
    }
    warped[i] = Apply(estimate.H_real_virtual, corners[i]);
    estimate.max_corner_shift_px =
        std::max(estimate.max_corner_shift_px, cv::norm(warped[i] - corners[i]));
  }
  double area = 0;
  bool convex = true;
  for (std::size_t i = 0; i < 4; ++i) {
    area += warped[i].x * warped[(i + 1) % 4].y - warped[(i + 1) % 4].x * warped[i].y;
    convex = convex && Cross(warped[i], warped[(i + 1) % 4], warped[(i + 2) % 4]) > 0;
  }
  area /= 2;
  const double diagonal = std::hypot(w, h);
  if (!convex || !(area > 0) ||
      std::abs(std::log(area / (w * h))) > config.max_log_area_change ||
      estimate.max_corner_shift_px > config.max_corner_shift_fraction * diagonal) {
    estimate.rejection = TransformRejection::kExcessiveDistortion;
    return estimate;
  }
  estimate.accepted = true;
  estimate.rejection = TransformRejection::kAccepted;
  return estimate;
}

}  // namespace svr::synthesis
