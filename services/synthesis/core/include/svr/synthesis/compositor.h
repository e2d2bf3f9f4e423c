#pragma once

// Compositing (issue 7, step 4; the paper's DVSN = m_N . PT(u_V) + m_P . u_R): warp the
// virtual image and the object mask with H_real_virtual, feather the mask edge inwards (so no
// virtual colour lands outside the warped mask), optionally let nearer real surfaces occlude
// the object (real depth vs the warped virtual depth) and match the object's colour to the
// real image's exposure, then alpha-blend into the real image.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

namespace svr::synthesis {

struct CompositorConfig {
  /// px, >= 0: alpha ramps from 0 at the mask edge to 1 this far inside; 0 = hard edge.
  double feather_px = 1.5;
  /// m, >= 0: a real surface occludes the object where it is nearer by more than this.
  double occlusion_margin_m = 0.02;
  /// Scale the object's colour per channel by the ratio of the real image's mean to the warped
  /// virtual image's mean outside the object (the worlds' exposure differs).
  bool match_exposure = false;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

struct CompositeResult {
  cv::Mat ar_rgb;       ///< CV_8UC3, the real image with the objects pasted in
  cv::Mat object_mask;  ///< CV_8UC1, 255 where the object is shown (alpha >= 0.5), else 0
};

/// @p real_rgb CV_8UC3; @p virtual_rgb CV_8UC3 and @p virtual_mask CV_8UC1 (0 / non-zero) of
/// one size, the real one's or another (an overscan render: H says where its pixels go).
/// @p real_depth and @p virtual_depth are both empty (no occlusion) or both CV_32FC1 of their
/// image's size, metres along the optical axis, 0 = unknown.
/// @throws std::invalid_argument for empty, mismatched or wrongly typed images, a non-finite
///   or singular H, or an invalid config.
CompositeResult Composite(const cv::Mat& real_rgb, const cv::Mat& virtual_rgb,
                          const cv::Mat& virtual_mask, const cv::Matx33d& H_real_virtual,
                          const CompositorConfig& config, const cv::Mat& real_depth = {},
                          const cv::Mat& virtual_depth = {});

}  // namespace svr::synthesis
