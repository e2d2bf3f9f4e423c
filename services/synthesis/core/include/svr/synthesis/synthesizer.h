#pragma once

// The DVSN pipeline of one paired frame (DESIGN.md "DVSN"; paper Sec. IV-B):
//   MAAF RoI (optional) -> matches (Matcher, told the RoI) -> MAAF filter -> robust
//   perspective transform with fallback -> segmentation of the virtual objects -> warp +
//   composite.
// A Synthesizer keeps the last good transform of its stream for the fallback; one per camera.
// It does not log: the report says what happened and the node decides what to tell.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "svr/synthesis/compositor.h"
#include "svr/synthesis/matcher.h"
#include "svr/synthesis/motion_filter.h"
#include "svr/synthesis/robust_transform.h"
#include "svr/synthesis/segmenter.h"

namespace svr::synthesis {

struct SynthesisConfig {
  MatcherConfig matcher;
  bool use_motion_filter = true;  ///< MAAF on the matcher's correspondences
  MotionFilterConfig motion_filter;
  CameraIntrinsics camera;  ///< of the real camera; MAAF projects the path with it
  TransformConfig transform;
  CompositorConfig compositor;
  /// Drop correspondences whose virtual point is on a virtual object or within
  /// object_match_margin_px of one: the object is not in the real image, so such a match is
  /// an outlier by construction, and a near object covers much of the virtual image.
  bool exclude_object_matches = true;
  int object_match_margin_px = 6;  ///< [0, 64]: about half the NC descriptor's support

  /// @throws std::invalid_argument naming the first offending field.
  void Validate() const;
};

/// One paired frame. Images are R G B (sensor_msgs rgb8), all of the same size, which must be
/// the camera's.
struct SynthesisInput {
  cv::Mat real_rgb;           ///< CV_8UC3
  cv::Mat virtual_rgb;        ///< CV_8UC3, rendered for the same instant
  cv::Mat virtual_instances;  ///< CV_16UC1 instance ids (for the instance-buffer segmenter)
  std::vector<std::uint16_t> virtual_object_ids;  ///< instance ids of the objects to paste
  cv::Mat real_depth;     ///< optional CV_32FC1, m; with virtual_depth: real occluders win
  cv::Mat virtual_depth;  ///< optional CV_32FC1, m
  /// The latest actions (speed, steer), oldest first; MAAF predicts the path from them. May be
  /// empty only when the motion filter is off.
  std::vector<DriveAction> actions;
};

/// Milliseconds spent per stage of one frame (steady clock).
struct StageTimes {
  double match_ms = 0;
  double filter_ms = 0;
  double transform_ms = 0;
  double segment_ms = 0;
  double composite_ms = 0;
  double total_ms = 0;
};

struct SynthesisReport {
  std::string matcher;                 ///< ToString(MatcherKind)
  bool motion_filter_applied = false;  ///< false when off or when the path is not in view
  int matches_before_filter = 0;      ///< what the matcher returned
  int matches_on_objects = 0;         ///< of those, dropped on virtual objects (exclude_object_matches)
  int matches_after_filter = 0;       ///< left for the fit after that and MAAF
  int inliers = 0;                     ///< of this frame's fit (0 if none)
  /// Of this frame's fit: TransformConfig::roi_model when the motion filter applied, else model.
  TransformModel transform_model = TransformModel::kHomography;
  cv::Matx33d H_real_virtual = cv::Matx33d::eye();  ///< the transform used
  TransformSource transform_source = TransformSource::kNotRequested;
  TransformRejection rejection = TransformRejection::kAccepted;  ///< of this frame's estimate
  std::optional<MotionRoi> roi;
  StageTimes times;
};

struct SynthesisResult {
  cv::Mat ar_rgb;       ///< CV_8UC3
  cv::Mat object_mask;  ///< CV_8UC1, where the objects were pasted
  SynthesisReport report;
};

class Synthesizer {
 public:
  /// @p segmenter defaults to InstanceBufferSegmenter.
  /// @throws std::invalid_argument if config.Validate() does.
  explicit Synthesizer(SynthesisConfig config, std::unique_ptr<Segmenter> segmenter = nullptr);
  ~Synthesizer();
  Synthesizer(Synthesizer&&) noexcept;
  Synthesizer& operator=(Synthesizer&&) noexcept;

  /// The AR image and report of one paired frame.
  /// @throws std::invalid_argument for empty, mismatched or wrongly typed images, images not
  ///   of the camera's size, or no actions while the motion filter is on.
  SynthesisResult Synthesize(const SynthesisInput& input);

  /// Registration only (matches -> object exclusion -> MAAF -> transform), filling the
  /// report's registration fields; Synthesize calls it with the segmenter's mask. Takes CV_8UC3
  /// RGB images and an optional CV_8UC1 @p virtual_object_mask (255 on the virtual objects).
  SynthesisReport Register(const cv::Mat& virtual_rgb, const cv::Mat& real_rgb,
                           const std::vector<DriveAction>& actions,
                           const cv::Mat& virtual_object_mask = cv::Mat());

  /// Forgets the previous good transform (start of a new sequence).
  void Reset();

  const SynthesisConfig& config() const { return config_; }

 private:
  SynthesisConfig config_;
  std::unique_ptr<Matcher> matcher_;
  std::unique_ptr<Segmenter> segmenter_;
  TransformTracker tracker_;
};

}  // namespace svr::synthesis
