#pragma once

// Registration of the virtual image to the real one goes through one interface (issue 7,
// step 2): a Matcher turns an image pair into correspondences, which the motion-aware filter
// (motion_filter.h) may prune and the robust perspective transform (robust_transform.h) fits.
//
//   none     no correspondences: the images are fused directly (the paper's "no registration")
//   sift_bf  SIFT keypoints, brute-force L2 matching, Lowe's ratio test (paper baseline)
//   kaze_bf  KAZE keypoints, brute-force L2 matching, ratio test (paper baseline)
//   ecc      OpenCV findTransformECC with a homography model initialised at identity; its
//            homography is handed on as a grid of exact correspondences, so the filter and the
//            robust fit treat it like any other matcher
//   nc       neighbourhood-consensus dense matcher (nc_matcher.h)

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "svr/synthesis/correspondence.h"
#include "svr/synthesis/motion_filter.h"
#include "svr/synthesis/nc_matcher.h"

namespace svr::synthesis {

enum class MatcherKind { kNone, kSiftBf, kKazeBf, kEcc, kNc };

/// "none", "sift_bf", "kaze_bf", "ecc", "nc" (the config and benchmark names).
std::string ToString(MatcherKind kind);
/// The inverse of ToString. @throws std::invalid_argument listing the known names.
MatcherKind MatcherKindFromString(const std::string& name);
/// Every kind, in the order above.
std::vector<MatcherKind> AllMatcherKinds();

/// SIFT+BF and KAZE+BF.
struct FeatureMatcherConfig {
  int max_features = 1000;  ///< >= 1; SIFT keeps the strongest, KAZE's are cut to the strongest
  double ratio = 0.8;       ///< in (0, 1]: best distance < ratio * second best (Lowe)
  void Validate() const;    ///< @throws std::invalid_argument naming the field
};

struct EccConfig {
  int max_iterations = 60;     ///< >= 1
  double epsilon = 1e-5;       ///< > 0: stop when the warp's update is smaller
  int gauss_filter_size = 5;   ///< odd >= 1: pre-smoothing inside findTransformECC
  int pyramid_levels = 2;      ///< >= 1: coarse-to-fine, each level half the size
  int grid_points = 8;         ///< >= 2 per side: correspondences handed on
  void Validate() const;       ///< @throws std::invalid_argument naming the field
};

struct MatcherConfig {
  MatcherKind kind = MatcherKind::kNc;
  FeatureMatcherConfig features;
  EccConfig ecc;
  NcConfig nc;
  void Validate() const;  ///< validates the part @p kind uses; @throws std::invalid_argument
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  /// Correspondences between @p virtual_gray and @p real_gray, both CV_8UC1 of the same
  /// non-empty size. Not const: a matcher may reuse buffers between calls (nc does). May be empty (nothing matched, or ECC did not converge).
  /// @throws std::invalid_argument for empty, differently sized or non-CV_8UC1 images.
  virtual Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) = 0;
  /// As Match, told that only correspondences whose real point lies in @p real_roi will be
  /// kept (MAAF). A matcher with a budget spends it there (nc); the default ignores the hint
  /// and the filter drops the rest afterwards. The result may still hold points outside.
  /// @throws std::invalid_argument as Match.
  virtual Correspondences MatchInRoi(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                                     const MotionRoi& real_roi);
  virtual MatcherKind kind() const = 0;
};

/// @throws std::invalid_argument if config.Validate() does.
std::unique_ptr<Matcher> MakeMatcher(const MatcherConfig& config);

}  // namespace svr::synthesis
