#pragma once

// The DVSN pipeline of one paired frame (DESIGN.md "DVSN"; paper Sec. IV-B):
//   segmentation of the virtual objects -> MAAF RoI (optional) -> matches (Matcher, told the
//   RoI) -> matches on the objects and outside the RoI dropped -> robust perspective transform
//   with fallback, and with the virtual depth the camera motion (camera_motion.h) -> warp +
//   composite, each object with the homography its depth and the motion induce.
// The virtual images may be rendered with an overscan margin (camera_motion.h): larger than the
// real image by the same 2 m px in width and height; matching sees their central part.
// A Synthesizer keeps the last good transform of its stream for the fallback; one per camera.
// It does not log: the report says what happened and the node decides what to tell.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "svr/synthesis/camera_motion.h"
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
  MountedCamera camera;  ///< of the real camera; MAAF projects the path with it
  TransformConfig transform;
  CompositorConfig compositor;
  /// Drop correspondences whose virtual point is on a virtual object or within
  /// object_match_margin_px of one: the object is not in the real image, so such a match is
  /// an outlier by construction, and a near object covers much of the virtual image.
  bool exclude_object_matches = true;
  int object_match_margin_px = 6;  ///< [0, 64]: about half the NC descriptor's support
  /// With a virtual depth image: warp each object by the camera motion and its own depth
  /// (camera_motion.h) rather than by the one transform of the background. Off by default:
  /// from the matches MAAF confines to its RoI the motion is poorly conditioned and worse than
  /// the RoI's similarity; with whole-image matching it is the best (docs/synthesis.md).
  bool depth_warp = false;
  CameraMotionConfig camera_motion;

  /// @throws std::invalid_argument naming the first offending field.
  void Validate() const;
};

/// The paper's two registration settings on @p base's other settings: "no registration"
/// (matcher none, no MAAF: the objects pasted with the identity transform) and SVR (NC + MAAF).
SynthesisConfig WithoutRegistration(SynthesisConfig base = {});
SynthesisConfig WithSvrRegistration(SynthesisConfig base = {});

/// One paired frame. Images are R G B (sensor_msgs rgb8). The real ones are of the camera's
/// size; the virtual ones all of one size, the camera's or larger by an overscan margin of m px
/// on every side (the same intrinsics with the principal point moved by m).
struct SynthesisInput {
  cv::Mat real_rgb;           ///< CV_8UC3
  cv::Mat virtual_rgb;        ///< CV_8UC3, rendered for the same instant
  cv::Mat virtual_instances;  ///< CV_16UC1 instance ids (for the instance-buffer segmenter)
  std::vector<std::uint16_t> virtual_object_ids;  ///< instance ids of the objects to paste
  cv::Mat real_depth;     ///< optional CV_32FC1, m along the optical axis; real occluders win
  /// Optional CV_32FC1, m along the optical axis, 0 = none: the depth warp, and with
  /// real_depth the occlusion.
  cv::Mat virtual_depth;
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

/// The homography an object was pasted with.
struct ObjectWarp {
  std::uint16_t instance_id = 0;
  cv::Matx33d H_real_virtual = cv::Matx33d::eye();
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
  /// The transform used for the image (and for objects without a depth warp), from the
  /// virtual image's pixels (overscan included) to the real image's.
  cv::Matx33d H_real_virtual = cv::Matx33d::eye();
  TransformSource transform_source = TransformSource::kNotRequested;
  TransformRejection rejection = TransformRejection::kAccepted;  ///< of this frame's estimate
  int overscan_px = 0;  ///< of the virtual images
  /// The camera motion (depth_warp with a virtual depth; else not requested / identity).
  CameraMotion motion;
  TransformSource motion_source = TransformSource::kNotRequested;
  TransformRejection motion_rejection = TransformRejection::kAccepted;
  int motion_inliers = 0;
  /// The objects were warped by the motion and their depth: the motion is this frame's
  /// estimate, or the previous one while the homography is not this frame's either.
  bool depth_warp_applied = false;
  std::vector<ObjectWarp> object_warps;  ///< per pasted object, far to near (Synthesize)
  std::optional<MotionRoi> roi;
  StageTimes times;
};

struct SynthesisResult {
  cv::Mat ar_rgb;       ///< CV_8UC3
  cv::Mat object_mask;  ///< CV_8UC1, where the objects were pasted
  SynthesisReport report;
};

/// The overscan margin of a virtual image over the real one: (virtual - real) / 2 px.
/// @throws std::invalid_argument unless the virtual image is as large or larger by the same
///   even number of px in width and height.
int OverscanOf(cv::Size virtual_image, cv::Size real_image);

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

  /// Registration only (matches -> object exclusion -> MAAF -> transform, and the camera
  /// motion when depth_warp and @p virtual_depth), filling the report's registration fields;
  /// Synthesize calls it with the segmenter's mask. Takes CV_8UC3 RGB images (the virtual one
  /// possibly with overscan), an optional CV_8UC1 @p virtual_object_mask (255 on the virtual
  /// objects) and an optional CV_32FC1 @p virtual_depth, both of the virtual image's size.
  SynthesisReport Register(const cv::Mat& virtual_rgb, const cv::Mat& real_rgb,
                           const std::vector<DriveAction>& actions,
                           const cv::Mat& virtual_object_mask = cv::Mat(),
                           const cv::Mat& virtual_depth = cv::Mat());

  /// Forgets the previous good transform (start of a new sequence).
  void Reset();

  /// Synthesizes with @p camera from the next frame on, as a Synthesizer built anew with it
  /// would: a new matcher, and no previous transform (it was of the other intrinsics).
  /// @throws std::invalid_argument if the config with @p camera fails Validate(); nothing
  ///   changes then.
  void SetCamera(const MountedCamera& camera);

  const SynthesisConfig& config() const { return config_; }

 private:
  SynthesisConfig config_;
  std::unique_ptr<Matcher> matcher_;
  std::unique_ptr<Segmenter> segmenter_;
  TransformTracker tracker_;
  FallbackTracker<CameraMotion> motion_tracker_;
};

}  // namespace svr::synthesis
