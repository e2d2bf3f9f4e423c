#pragma once

// The robust perspective transform PT of the paper (Sec. IV-B): a homography H_real_virtual
// (p_real ~ H p_virtual, homogeneous pixels) fitted to correspondences with OpenCV's USAC
// MAGSAC++ (cv::USAC_MAGSAC), then sanity-checked, because a transform that passes the
// estimator can still be useless: too few inliers, numerically degenerate, or a warp that
// folds or stretches the image far beyond what colocation errors of a few centimetres and
// tenths of a degree can cause. TransformTracker turns a rejected estimate into a fallback:
// the previous good transform while it is recent, else identity (fuse directly).
//
// Two models: the full homography for matches spread over the image, and a similarity (a
// perspective transform with last row 0 0 1 and no shear) for matches that MAAF confined to
// its RoI. Fitted to a third of the image (the road ahead: texture in a band at the horizon,
// little on the asphalt), a homography's perspective and shear terms are barely constrained
// and extrapolate badly to where the objects are; colocation errors of a few centimetres
// and tenths of a degree move the image mostly by a shift, a roll and a scale, which a
// similarity has, and the rest is parallax, which no single transform has (docs/synthesis.md).

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "svr/synthesis/correspondence.h"
#include "svr/synthesis/fallback_tracker.h"

namespace svr::synthesis {

/// The model PT is fitted with.
enum class TransformModel {
  kHomography,  ///< 8 DOF, USAC MAGSAC++ (cv::findHomography)
  /// 4 DOF (shift, rotation, uniform scale), RANSAC then Levenberg-Marquardt
  /// (cv::estimateAffinePartial2D; OpenCV has no USAC for it); the same threshold and checks.
  kSimilarity,
};
std::string ToString(TransformModel model);
/// "homography" | "similarity". @throws std::invalid_argument for another name.
TransformModel TransformModelFromString(const std::string& name);

struct TransformConfig {
  /// The model for matches from the whole image.
  TransformModel model = TransformModel::kHomography;
  /// The model for matches confined to MAAF's RoI (Synthesizer); see the file comment.
  TransformModel roi_model = TransformModel::kSimilarity;
  double reprojection_threshold_px = 2.0;  ///< > 0: the estimator's inlier threshold
  int max_iterations = 2000;               ///< >= 1
  double confidence = 0.999;               ///< in (0, 1)
  int min_inliers = 15;                    ///< >= 4
  /// > 1: largest condition number of H in normalised image coordinates (the image centred
  /// and scaled to [-1, 1]); near-identity warps are ~1, degenerate fits blow up.
  double max_condition = 4.0;
  /// > 0: largest shift of an image corner under H, as a fraction of the image diagonal.
  double max_corner_shift_fraction = 0.15;
  /// > 0: largest |log(area of the warped image / area of the image)|.
  double max_log_area_change = 0.3;
  /// >= 0: frames a previous good transform may stand in for a rejected one.
  int max_fallback_age_frames = 10;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Why an estimate was rejected.
enum class TransformRejection {
  kAccepted,
  kTooFewMatches,         ///< fewer correspondences than min_inliers
  kEstimationFailed,      ///< the estimator found no model
  kTooFewInliers,
  kIllConditioned,
  kExcessiveDistortion,   ///< a corner moved too far, the area changed too much, or it folds
};
std::string ToString(TransformRejection rejection);

struct TransformEstimate {
  bool accepted = false;
  TransformRejection rejection = TransformRejection::kTooFewMatches;
  cv::Matx33d H_real_virtual = cv::Matx33d::eye();  ///< the fit (identity if none)
  int inliers = 0;
  std::vector<std::uint8_t> inlier_mask;  ///< per correspondence, 1 = inlier (empty if no fit)
  double condition = 0;                   ///< of the fit, as checked
  double max_corner_shift_px = 0;         ///< of the fit, as checked
};

/// Fits H_real_virtual with @p model and checks it for images of @p image_size.
/// @throws std::invalid_argument for an empty image size or an invalid config.
TransformEstimate EstimatePerspectiveTransform(const Correspondences& matches,
                                               cv::Size image_size,
                                               const TransformConfig& config,
                                               TransformModel model);
/// As above with config.model.
TransformEstimate EstimatePerspectiveTransform(const Correspondences& matches,
                                               cv::Size image_size,
                                               const TransformConfig& config);

/// Keeps the last accepted homography of a stream of frames (identity = no registration).
class TransformTracker {
 public:
  struct Decision {
    cv::Matx33d H_real_virtual = cv::Matx33d::eye();
    TransformSource source = TransformSource::kIdentity;
  };

  /// @throws std::invalid_argument if @p max_fallback_age_frames < 0.
  explicit TransformTracker(int max_fallback_age_frames)
      : tracker_(max_fallback_age_frames, cv::Matx33d::eye()) {}
  /// The transform for this frame given its estimate.
  Decision Update(const TransformEstimate& estimate) {
    const auto d = tracker_.Update(estimate.accepted, estimate.H_real_virtual);
    return {d.model, d.source};
  }
  /// Forgets the last accepted transform (a new sequence, a relocalisation).
  void Reset() { tracker_.Reset(); }

 private:
  FallbackTracker<cv::Matx33d> tracker_;
};

}  // namespace svr::synthesis
