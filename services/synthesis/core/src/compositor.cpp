#include "svr/synthesis/compositor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "image_checks.h"

namespace svr::synthesis {

void CompositorConfig::Validate() const {
  if (!(std::isfinite(feather_px) && feather_px >= 0)) {
    throw std::invalid_argument("CompositorConfig: feather_px must be finite and >= 0, got " +
                                std::to_string(feather_px));
  }
  if (!(std::isfinite(occlusion_margin_m) && occlusion_margin_m >= 0)) {
    throw std::invalid_argument("CompositorConfig: occlusion_margin_m must be finite and >= 0, got " +
                                std::to_string(occlusion_margin_m));
  }
}

CompositeResult Composite(const cv::Mat& real_rgb, const cv::Mat& virtual_rgb,
                          const cv::Mat& virtual_mask, const cv::Matx33d& H_real_virtual,
                          const CompositorConfig& config, const cv::Mat& real_depth,
                          const cv::Mat& virtual_depth) {
  const std::string where = "Composite";
  config.Validate();
  detail::RequireImage(real_rgb, CV_8UC3, where, "real_rgb");
  detail::RequireImage(virtual_rgb, CV_8UC3, where, "virtual_rgb");
  detail::RequireImage(virtual_mask, CV_8UC1, where, "virtual_mask");
  detail::RequireSameSize(virtual_mask, virtual_rgb, where, "virtual_mask", "virtual_rgb");
  const bool with_depth = !real_depth.empty() || !virtual_depth.empty();
  if (with_depth) {
    detail::RequireImage(real_depth, CV_32FC1, where, "real_depth");
    detail::RequireImage(virtual_depth, CV_32FC1, where, "virtual_depth");
    detail::RequireSameSize(real_depth, real_rgb, where, "real_depth", "real_rgb");
    detail::RequireSameSize(virtual_depth, virtual_rgb, where, "virtual_depth", "virtual_rgb");
  }
  if (!cv::checkRange(cv::Mat(H_real_virtual)) || std::abs(cv::determinant(H_real_virtual)) < 1e-12) {
    throw std::invalid_argument("Composite: H_real_virtual must be finite and invertible");
  }
  const cv::Size size = real_rgb.size();
  cv::Mat warped_rgb;
  cv::Mat warped_mask;
  cv::warpPerspective(virtual_rgb, warped_rgb, H_real_virtual, size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT);
  // Bilinear then 50 % threshold: the warped mask's edge is where the warped boundary is.
  cv::warpPerspective(virtual_mask, warped_mask, H_real_virtual, size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT);
  cv::threshold(warped_mask, warped_mask, 127, 255, cv::THRESH_BINARY);
  if (with_depth) {
    cv::Mat warped_depth;
    cv::warpPerspective(virtual_depth, warped_depth, H_real_virtual, size, cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT);
    const float margin = static_cast<float>(config.occlusion_margin_m);
    for (int y = 0; y < size.height; ++y) {
      const auto* real = real_depth.ptr<float>(y);
      const auto* object = warped_depth.ptr<float>(y);
      auto* mask = warped_mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < size.width; ++x) {
        if (mask[x] && real[x] > 0 && object[x] > 0 && real[x] < object[x] - margin) mask[x] = 0;
      }
    }
  }
  // Feather inwards: alpha = distance to the mask's outside / feather, capped at 1, so the
  // object never covers a pixel outside the warped mask.
  cv::Mat alpha;
  if (config.feather_px > 0) {
    cv::distanceTransform(warped_mask, alpha, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    alpha = cv::min(alpha / config.feather_px, 1.0);
  } else {
    warped_mask.convertTo(alpha, CV_32F, 1.0 / 255.0);
  }
  cv::Vec3f gain(1, 1, 1);
  if (config.match_exposure) {
    // Both images show the same scene outside the object (after registration): the ratio of
    // their means there is the exposure difference between the worlds.
    cv::Mat valid;
    cv::Mat warped_support;
    cv::warpPerspective(cv::Mat(virtual_mask.size(), CV_8UC1, cv::Scalar(255)), warped_support,
                        H_real_virtual, size, cv::INTER_NEAREST, cv::BORDER_CONSTANT);
    cv::bitwise_and(warped_support, ~warped_mask, valid);
    if (cv::countNonZero(valid) > 0) {
      const cv::Scalar real_mean = cv::mean(real_rgb, valid);
      const cv::Scalar virtual_mean = cv::mean(warped_rgb, valid);
      for (int c = 0; c < 3; ++c) {
        gain[c] = virtual_mean[c] > 1 ? static_cast<float>(real_mean[c] / virtual_mean[c]) : 1.0F;
      }
    }
  }
  CompositeResult result;
  result.ar_rgb = real_rgb.clone();
  result.object_mask = cv::Mat::zeros(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const auto* a = alpha.ptr<float>(y);
    const auto* v = warped_rgb.ptr<cv::Vec3b>(y);
    auto* out = result.ar_rgb.ptr<cv::Vec3b>(y);
    auto* mask = result.object_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      if (a[x] <= 0) continue;
      for (int c = 0; c < 3; ++c) {
        const float object = std::min(255.0F, v[x][c] * gain[c]);
        out[x][c] = cv::saturate_cast<std::uint8_t>(a[x] * object + (1 - a[x]) * out[x][c]);
      }
      if (a[x] >= 0.5F) mask[x] = 255;
    }
  }
  return result;
}

}  // namespace svr::synthesis
