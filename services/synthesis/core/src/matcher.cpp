#include "svr/synthesis/matcher.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "image_checks.h"

namespace svr::synthesis {
namespace {

void RequirePair(const cv::Mat& virtual_gray, const cv::Mat& real_gray, const std::string& where) {
  detail::RequireImage(virtual_gray, CV_8UC1, where, "virtual image");
  detail::RequireImage(real_gray, CV_8UC1, where, "real image");
  detail::RequireSameSize(real_gray, virtual_gray, where, "real image", "virtual image");
}

class NoneMatcher final : public Matcher {
 public:
  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) override {
    RequirePair(virtual_gray, real_gray, "Matcher(none)::Match");
    return {};
  }
  MatcherKind kind() const override { return MatcherKind::kNone; }
};

// SIFT or KAZE keypoints, brute-force L2 matching of the virtual descriptors against the real
// ones, Lowe's ratio test: the paper's two baselines.
class FeatureBfMatcher final : public Matcher {
 public:
  FeatureBfMatcher(MatcherKind kind, const FeatureMatcherConfig& config)
      : kind_(kind), config_(config) {
    if (kind == MatcherKind::kSiftBf) {
      detector_ = cv::SIFT::create(config.max_features);
    } else {
      detector_ = cv::KAZE::create();
    }
  }

  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) override {
    RequirePair(virtual_gray, real_gray, "Matcher(" + ToString(kind_) + ")::Match");
    std::vector<cv::KeyPoint> virtual_keys;
    std::vector<cv::KeyPoint> real_keys;
    cv::Mat virtual_desc;
    cv::Mat real_desc;
    Detect(virtual_gray, virtual_keys, virtual_desc);
    Detect(real_gray, real_keys, real_desc);
    if (virtual_keys.size() < 2 || real_keys.size() < 2) return {};
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> knn;
    matcher.knnMatch(virtual_desc, real_desc, knn, 2);
    Correspondences out;
    for (const auto& candidates : knn) {
      if (candidates.size() < 2) continue;
      if (candidates[0].distance >= static_cast<float>(config_.ratio) * candidates[1].distance) {
        continue;
      }
      const cv::DMatch& m = candidates[0];
      // Score: the ratio margin, 1 for an unambiguous match, 0 at the ratio threshold.
      const float margin = 1.0F - candidates[0].distance / std::max(candidates[1].distance, 1e-6F);
      out.push_back({virtual_keys[static_cast<std::size_t>(m.queryIdx)].pt,
                     real_keys[static_cast<std::size_t>(m.trainIdx)].pt, margin});
    }
    return out;
  }
  MatcherKind kind() const override { return kind_; }

 private:
  void Detect(const cv::Mat& gray, std::vector<cv::KeyPoint>& keys, cv::Mat& desc) const {
    detector_->detect(gray, keys);
    // KAZE has no cap on the number of keypoints; keep the strongest like SIFT does.
    cv::KeyPointsFilter::retainBest(keys, config_.max_features);
    detector_->compute(gray, keys, desc);
  }

  MatcherKind kind_;
  FeatureMatcherConfig config_;
  cv::Ptr<cv::Feature2D> detector_;
};

// findTransformECC with a homography, coarse to fine from identity. The template is the
// virtual image and the input the real one, so the warp maps virtual pixels to real pixels.
class EccMatcher final : public Matcher {
 public:
  explicit EccMatcher(const EccConfig& config) : config_(config) {}

  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) override {
    RequirePair(virtual_gray, real_gray, "Matcher(ecc)::Match");
    std::vector<cv::Mat> virtual_levels{virtual_gray};
    std::vector<cv::Mat> real_levels{real_gray};
    for (int level = 1; level < config_.pyramid_levels; ++level) {
      if (virtual_levels.back().cols < 32 || virtual_levels.back().rows < 32) break;
      cv::Mat v;
      cv::Mat r;
      cv::pyrDown(virtual_levels.back(), v);
      cv::pyrDown(real_levels.back(), r);
      virtual_levels.push_back(v);
      real_levels.push_back(r);
    }
    cv::Mat warp = cv::Mat::eye(3, 3, CV_32F);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    config_.max_iterations, config_.epsilon);
    for (int level = static_cast<int>(virtual_levels.size()) - 1; level >= 0; --level) {
      try {
        cv::findTransformECC(virtual_levels[static_cast<std::size_t>(level)],
                             real_levels[static_cast<std::size_t>(level)], warp,
                             cv::MOTION_HOMOGRAPHY, criteria, cv::noArray(),
                             config_.gauss_filter_size);
      } catch (const cv::Exception&) {
        return {};  // did not converge: no correspondences, the robust fit falls back
      }
      if (level > 0) {
        // To the next finer level: pyrDown centres coarse pixel i on fine pixel 2 i, so
        // p_fine = S p_coarse with S = diag(2, 2, 1) and H_fine = S H_coarse S^-1.
        const cv::Matx33f scale(2, 0, 0, 0, 2, 0, 0, 0, 1);
        const cv::Matx33f inverse(0.5F, 0, 0, 0, 0.5F, 0, 0, 0, 1);
        warp = cv::Mat(scale * cv::Matx33f(warp) * inverse);
      }
    }
    Correspondences out;
    const cv::Matx33d H(warp);
    const int n = config_.grid_points;
    for (int gy = 0; gy < n; ++gy) {
      for (int gx = 0; gx < n; ++gx) {
        const double x = (gx + 0.5) * virtual_gray.cols / n - 0.5;
        const double y = (gy + 0.5) * virtual_gray.rows / n - 0.5;
        const cv::Vec3d p = H * cv::Vec3d(x, y, 1);
        if (std::abs(p[2]) < 1e-9) continue;
        out.push_back({cv::Point2f(static_cast<float>(x), static_cast<float>(y)),
                       cv::Point2f(static_cast<float>(p[0] / p[2]),
                                   static_cast<float>(p[1] / p[2])),
                       1.0F});
      }
    }
    return out;
  }
  MatcherKind kind() const override { return MatcherKind::kEcc; }

 private:
  EccConfig config_;
};

class NcMatcherAdapter final : public Matcher {
 public:
  explicit NcMatcherAdapter(const NcConfig& config) : matcher_(config) {}
  Correspondences Match(const cv::Mat& virtual_gray, const cv::Mat& real_gray) override {
    return matcher_.Match(virtual_gray, real_gray);
  }
  Correspondences MatchInRoi(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                             const MotionRoi& real_roi) override {
    return matcher_.Match(virtual_gray, real_gray, real_roi);
  }
  MatcherKind kind() const override { return MatcherKind::kNc; }

 private:
  NcMatcher matcher_;
};

}  // namespace

Correspondences Matcher::MatchInRoi(const cv::Mat& virtual_gray, const cv::Mat& real_gray,
                                    const MotionRoi& /*real_roi*/) {
  return Match(virtual_gray, real_gray);
}

std::string ToString(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::kNone: return "none";
    case MatcherKind::kSiftBf: return "sift_bf";
    case MatcherKind::kKazeBf: return "kaze_bf";
    case MatcherKind::kEcc: return "ecc";
    case MatcherKind::kNc: return "nc";
  }
  return "unknown";
}

std::vector<MatcherKind> AllMatcherKinds() {
  return {MatcherKind::kNone, MatcherKind::kSiftBf, MatcherKind::kKazeBf, MatcherKind::kEcc,
          MatcherKind::kNc};
}

MatcherKind MatcherKindFromString(const std::string& name) {
  std::string known;
  for (MatcherKind kind : AllMatcherKinds()) {
    if (ToString(kind) == name) return kind;
    known += (known.empty() ? "" : ", ") + ToString(kind);
  }
  throw std::invalid_argument("unknown matcher '" + name + "'; known: " + known);
}

void FeatureMatcherConfig::Validate() const {
  if (max_features < 1) {
    throw std::invalid_argument("FeatureMatcherConfig: max_features must be >= 1, got " +
                                std::to_string(max_features));
  }
  if (!(ratio > 0 && ratio <= 1)) {
    throw std::invalid_argument("FeatureMatcherConfig: ratio must be in (0, 1], got " +
                                std::to_string(ratio));
  }
}

void EccConfig::Validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("EccConfig: " + what);
  };
  if (max_iterations < 1) fail("max_iterations must be >= 1, got " + std::to_string(max_iterations));
  if (!(epsilon > 0)) fail("epsilon must be > 0, got " + std::to_string(epsilon));
  if (gauss_filter_size < 1 || gauss_filter_size % 2 == 0) {
    fail("gauss_filter_size must be odd and >= 1, got " + std::to_string(gauss_filter_size));
  }
  if (pyramid_levels < 1) fail("pyramid_levels must be >= 1, got " + std::to_string(pyramid_levels));
  if (grid_points < 2) fail("grid_points must be >= 2, got " + std::to_string(grid_points));
}

void MatcherConfig::Validate() const {
  switch (kind) {
    case MatcherKind::kNone: return;
    case MatcherKind::kSiftBf:
    case MatcherKind::kKazeBf: features.Validate(); return;
    case MatcherKind::kEcc: ecc.Validate(); return;
    case MatcherKind::kNc: nc.Validate(); return;
  }
  throw std::invalid_argument("MatcherConfig: unknown kind " +
                              std::to_string(static_cast<int>(kind)));
}

std::unique_ptr<Matcher> MakeMatcher(const MatcherConfig& config) {
  config.Validate();
  switch (config.kind) {
    case MatcherKind::kNone: return std::make_unique<NoneMatcher>();
    case MatcherKind::kSiftBf:
    case MatcherKind::kKazeBf: return std::make_unique<FeatureBfMatcher>(config.kind, config.features);
    case MatcherKind::kEcc: return std::make_unique<EccMatcher>(config.ecc);
    case MatcherKind::kNc: return std::make_unique<NcMatcherAdapter>(config.nc);
  }
  throw std::invalid_argument("MakeMatcher: unknown kind");
}

}  // namespace svr::synthesis
