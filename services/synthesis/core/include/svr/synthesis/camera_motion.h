#pragma once

// Depth-aware registration (docs/synthesis.md, "Depth-aware warp"): one homography maps the
// virtual image to the real one only for points on one plane; a virtual object a few tens of
// centimetres in front of the camera moves by parallax against the background it is matched
// on, by up to ~20 px at a 4 cm colocation error on the LIMO camera. The virtual world renders
// depth with every image, so each match's virtual point is a 3-D point: the rigid motion of
// the camera between the two worlds (X_real_virtual, virtual camera -> real camera) follows by
// PnP, and every object gets the homography that this motion and the object's own depth
// induce, fitted to the exact re-projection of its pixels.
//
// Frames: both cameras are the ROS optical frame (z forward, x right, y down). The virtual
// image may be rendered with an overscan margin m on every side (the real camera's intrinsics
// with the principal point moved by m, at the same focal lengths), so that an object the real
// camera sees at its image border is in the virtual image whole.

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "svr/synthesis/correspondence.h"
#include "svr/synthesis/motion_filter.h"
#include "svr/synthesis/robust_transform.h"

namespace svr::synthesis {

struct CameraMotionConfig {
  double reprojection_threshold_px = 2.0;  ///< > 0: PnP RANSAC's inlier threshold
  /// >= 1: on the benchmark 100 find the motion as well as 500 (NC: mean OD 0.96 vs 0.95 %)
  /// and bound the time of frames with few inliers.
  int max_iterations = 100;
  double confidence = 0.999;               ///< in (0, 1)
  int min_inliers = 15;                    ///< >= 6
  /// m, > 0: a match's virtual point farther than this carries no parallax (sky, far walls);
  /// it is left out of the motion, whose translation it cannot constrain.
  double max_depth_m = 30.0;
  /// > 0: a match's virtual point is left out when the inverse depth in its 3 x 3
  /// neighbourhood bends (second difference) by more than this fraction of its own: it lies
  /// on a depth edge, where its 3-D point is ambiguous. A plane's inverse depth does not bend.
  double max_depth_edge_ratio = 0.05;
  /// m, > 0, and rad, > 0: the largest motion accepted. Colocation errors are centimetres and
  /// tenths of a degree; a larger motion is a wrong fit.
  double max_translation_m = 0.25;
  double max_rotation_rad = 0.087;  ///< 5 deg
  int max_fallback_age_frames = 10;  ///< >= 0: frames a previous motion may stand in

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// x_real = R x_virtual + t (points in the cameras' optical frames).
struct CameraMotion {
  cv::Matx33d R_real_virtual = cv::Matx33d::eye();
  cv::Vec3d t_real_virtual = cv::Vec3d(0, 0, 0);  ///< m
};

struct CameraMotionEstimate {
  bool accepted = false;
  /// kTooFewMatches: fewer matches with a usable depth than min_inliers; kExcessiveDistortion:
  /// the motion exceeds max_translation_m / max_rotation_rad.
  TransformRejection rejection = TransformRejection::kTooFewMatches;
  CameraMotion motion;  ///< the fit (identity if none)
  int usable_matches = 0;  ///< with a depth that passed the checks
  int inliers = 0;
};

/// Pinhole intrinsics of the virtual image: the real camera's, with the principal point moved
/// by @p overscan_px (>= 0) and the size grown by 2 overscan_px.
MountedCamera OverscanIntrinsics(const MountedCamera& real_camera, int overscan_px);

/// The camera motion from @p matches (virtual points in the pixels of @p virtual_camera's image,
/// real points in @p real_camera's), their depths in @p virtual_depth (CV_32FC1, metres along
/// the optical axis, 0 = none, of virtual_camera's size). Distortion is ignored (the twin's
/// camera is a pinhole and synthesis registers undistorted images).
/// @throws std::invalid_argument for a wrongly typed or sized depth image or a bad config.
CameraMotionEstimate EstimateCameraMotion(const Correspondences& matches, const cv::Mat& virtual_depth,
                                          const MountedCamera& virtual_camera,
                                          const MountedCamera& real_camera,
                                          const CameraMotionConfig& config);

/// The homography p_real ~ H p_virtual that @p motion induces on the pixels where
/// @p object_mask (CV_8UC1, non-zero, virtual image) has a depth: least squares over up to
/// ~200 of them, each re-projected exactly. nullopt when fewer than 8 have a depth or the fit
/// is degenerate.
std::optional<cv::Matx33d> ObjectHomography(const CameraMotion& motion, const cv::Mat& object_mask,
                                            const cv::Mat& virtual_depth,
                                            const MountedCamera& virtual_camera,
                                            const MountedCamera& real_camera);

/// Median depth of @p object_mask's pixels with a depth (0 if none): the compositing order.
double MedianObjectDepth(const cv::Mat& object_mask, const cv::Mat& virtual_depth);

}  // namespace svr::synthesis
