// Registration end to end on a rendered view of the shipped MoCAM twin: a known homography
// applied to the image must be recovered by every matcher + the robust perspective transform
// within 0.5 px RMS reprojection error (issue 7's criterion), also for the neighbourhood
// consensus matcher when the "real" image also differs in exposure, gamma and noise.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/synthesis/matcher.h"
#include "svr/synthesis/robust_transform.h"
#include "test_images.h"

namespace svr::synthesis {
namespace {

// Issue 7: "a known homography applied to an image is recovered within 0.5 px".
constexpr double kMaxRmsReprojectionErrorPx = 0.5;

// A drift of the size colocation leaves: a shift of a few pixels, 0.6 degrees of roll,
// 1.5 % zoom and a little perspective.
cv::Matx33d KnownHomography() {
  const double angle = 0.6 * CV_PI / 180;
  const double scale = 1.015;
  const double c = scale * std::cos(angle);
  const double s = scale * std::sin(angle);
  // Rotate and scale about the image centre (159.5, 119.5), then shift by (4.3, -2.7).
  const cv::Matx33d to_centre(1, 0, -159.5, 0, 1, -119.5, 0, 0, 1);
  const cv::Matx33d back(1, 0, 159.5 + 4.3, 0, 1, 119.5 - 2.7, 0, 0, 1);
  const cv::Matx33d rotation(c, -s, 0, s, c, 0, 2e-5, -1e-5, 1);
  return back * rotation * to_centre;
}

cv::Mat Gray(const cv::Mat& rgb) {
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

// The physical world's camera in mocam_city.physical.yaml: gain 0.9, gamma 1.1, noise 0.015.
cv::Mat WithPhysicalAppearance(const cv::Mat& gray) {
  cv::Mat f;
  gray.convertTo(f, CV_32F, 1.0 / 255.0);
  f *= 0.9;
  cv::pow(f, 1.0 / 1.1, f);
  cv::Mat noise(f.size(), CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0, 0.015);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0);
  return out;
}

class KnownHomographyTest : public ::testing::TestWithParam<MatcherKind> {};

TEST_P(KnownHomographyTest, RecoversItWithinHalfAPixel) {
  const cv::Mat virtual_gray = Gray(test::RenderMocamView());
  const cv::Matx33d H_true = KnownHomography();
  const cv::Mat real_gray = test::Warp(virtual_gray, H_true);
  MatcherConfig config;
  config.kind = GetParam();
  const auto matcher = MakeMatcher(config);
  const Correspondences matches = matcher->Match(virtual_gray, real_gray);
  const TransformEstimate estimate =
      EstimatePerspectiveTransform(matches, virtual_gray.size(), TransformConfig{});
  ASSERT_TRUE(estimate.accepted) << ToString(estimate.rejection) << " with " << matches.size()
                                 << " matches";
  // Identity would be off by several pixels: the test can fail.
  ASSERT_GT(test::RmsReprojectionError(cv::Matx33d::eye(), H_true, virtual_gray.size()), 4.0);
  EXPECT_LT(test::RmsReprojectionError(estimate.H_real_virtual, H_true, virtual_gray.size()),
            kMaxRmsReprojectionErrorPx)
      << ToString(GetParam()) << ": " << matches.size() << " matches, " << estimate.inliers
      << " inliers";
}

INSTANTIATE_TEST_SUITE_P(EveryMatcher, KnownHomographyTest,
                         ::testing::Values(MatcherKind::kSiftBf, MatcherKind::kKazeBf,
                                           MatcherKind::kEcc, MatcherKind::kNc),
                         [](const auto& info) { return ToString(info.param); });

TEST(NcMatcherRegistration, RecoversAKnownHomographyAcrossAnAppearanceChange) {
  const cv::Mat virtual_gray = Gray(test::RenderMocamView());
  const cv::Matx33d H_true = KnownHomography();
  const cv::Mat real_gray = WithPhysicalAppearance(test::Warp(virtual_gray, H_true));
  NcMatcher matcher(NcConfig{});
  const Correspondences matches = matcher.Match(virtual_gray, real_gray);
  const TransformEstimate estimate =
      EstimatePerspectiveTransform(matches, virtual_gray.size(), TransformConfig{});
  ASSERT_TRUE(estimate.accepted) << ToString(estimate.rejection);
  EXPECT_LT(test::RmsReprojectionError(estimate.H_real_virtual, H_true, virtual_gray.size()),
            kMaxRmsReprojectionErrorPx);
}

TEST(NcMatcherRegistration, MostMatchesAreCorrectBeforeTheRobustFit) {
  const cv::Mat virtual_gray = Gray(test::RenderMocamView());
  const cv::Matx33d H_true = KnownHomography();
  const cv::Mat real_gray = test::Warp(virtual_gray, H_true);
  const Correspondences matches = NcMatcher(NcConfig{}).Match(virtual_gray, real_gray);
  ASSERT_GE(matches.size(), 50U);
  int within_one_px = 0;
  for (const Correspondence& m : matches) {
    const cv::Vec3d p = H_true * cv::Vec3d(m.virtual_px.x, m.virtual_px.y, 1);
    if (std::hypot(p[0] / p[2] - m.real_px.x, p[1] / p[2] - m.real_px.y) < 1.0) ++within_one_px;
  }
  // Consensus + refinement: at least three quarters land within a pixel of the truth.
  EXPECT_GE(within_one_px * 4, static_cast<int>(matches.size()) * 3)
      << within_one_px << " of " << matches.size();
}

// MAAF's RoI as a hint: NC spends its refinement budget on real cells inside the RoI, so more
// correspondences are left there than when the whole image is matched and MAAF filters after.
TEST(NcMatcherRegistration, WithARoiSpendsItsBudgetInsideAndRecoversTheHomographyThere) {
  const cv::Mat virtual_gray = Gray(test::RenderMocamView());
  const cv::Matx33d H_true = KnownHomography();
  const cv::Mat real_gray = WithPhysicalAppearance(test::Warp(virtual_gray, H_true));
  const std::optional<MotionRoi> roi =
      ComputeMotionRoi({{0.5, 0.0}}, test::RobotCameraIntrinsics(), MotionFilterConfig{});
  ASSERT_TRUE(roi.has_value());
  NcMatcher matcher(NcConfig{});
  const std::size_t whole_then_filtered = KeepInsideRoi(matcher.Match(virtual_gray, real_gray), *roi).size();
  const Correspondences hinted = matcher.Match(virtual_gray, real_gray, *roi);
  const Correspondences hinted_inside = KeepInsideRoi(hinted, *roi);
  EXPECT_GT(hinted_inside.size(), whole_then_filtered);
  // Every match starts at a real cell inside the RoI; refinement moves it by <= 6 px, so only
  // those near the border can leave it.
  EXPECT_GE(hinted_inside.size() * 10, hinted.size() * 9) << hinted_inside.size() << " of " << hinted.size();
  const TransformEstimate estimate =
      EstimatePerspectiveTransform(hinted_inside, virtual_gray.size(), TransformConfig{});
  ASSERT_TRUE(estimate.accepted) << ToString(estimate.rejection);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < virtual_gray.rows; y += 8) {
    for (int x = 0; x < virtual_gray.cols; x += 8) {
      if (!roi->Contains(cv::Point2f(static_cast<float>(x), static_cast<float>(y)))) continue;
      const cv::Vec3d a = estimate.H_real_virtual * cv::Vec3d(x, y, 1);
      const cv::Vec3d b = H_true * cv::Vec3d(x, y, 1);
      sum += std::pow(a[0] / a[2] - b[0] / b[2], 2) + std::pow(a[1] / a[2] - b[1] / b[2], 2);
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(std::sqrt(sum / n), kMaxRmsReprojectionErrorPx);
}

// Matchers without a budget ignore the hint: MAAF filters their output afterwards.
TEST(MatcherFactory, MatchersWithoutABudgetIgnoreTheRoiHint) {
  const cv::Mat gray = Gray(test::RenderMocamView());
  const cv::Mat warped = test::Warp(gray, KnownHomography());
  const std::optional<MotionRoi> roi =
      ComputeMotionRoi({{0.5, 0.0}}, test::RobotCameraIntrinsics(), MotionFilterConfig{});
  ASSERT_TRUE(roi.has_value());
  MatcherConfig config;
  config.kind = MatcherKind::kSiftBf;
  const auto matcher = MakeMatcher(config);
  EXPECT_EQ(matcher->MatchInRoi(gray, warped, *roi).size(), matcher->Match(gray, warped).size());
}

TEST(MatcherFactory, NamesRoundTripAndUnknownNamesAreListed) {
  for (MatcherKind kind : AllMatcherKinds()) EXPECT_EQ(MatcherKindFromString(ToString(kind)), kind);
  try {
    MatcherKindFromString("orb");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("unknown matcher 'orb'; known: none, sift_bf, kaze_bf, ecc, nc"));
  }
}

TEST(MatcherFactory, NoneGivesNoCorrespondences) {
  const cv::Mat gray = Gray(test::RenderMocamView());
  MatcherConfig config;
  config.kind = MatcherKind::kNone;
  EXPECT_TRUE(MakeMatcher(config)->Match(gray, gray).empty());
}

TEST(MatcherFactory, RejectsBadImagesWithClearMessages) {
  const cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(0));
  for (MatcherKind kind : AllMatcherKinds()) {
    MatcherConfig config;
    config.kind = kind;
    const auto matcher = MakeMatcher(config);
    EXPECT_THAT([&] { matcher->Match(cv::Mat(), gray); },
                ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("virtual image is empty")));
    EXPECT_THAT([&] { matcher->Match(gray, cv::Mat(240, 320, CV_8UC3)); },
                ::testing::ThrowsMessage<std::invalid_argument>(
                    ::testing::HasSubstr("real image must be CV_8UC1, got CV_8UC3")));
    EXPECT_THAT([&] { matcher->Match(gray, cv::Mat(120, 160, CV_8UC1)); },
                ::testing::ThrowsMessage<std::invalid_argument>(
                    ::testing::HasSubstr("real image is 160x120 but virtual image is 320x240")));
  }
}

TEST(MatcherFactory, RejectsInvalidConfigs) {
  MatcherConfig config;
  config.kind = MatcherKind::kSiftBf;
  config.features.ratio = 1.5;
  EXPECT_THAT([&] { MakeMatcher(config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("FeatureMatcherConfig: ratio must be in (0, 1], got 1.5")));
  config.kind = MatcherKind::kNc;
  config.nc.cell_px = 2;
  EXPECT_THAT([&] { MakeMatcher(config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("NcConfig: cell_px must be >= 4, got 2")));
  config.nc.cell_px = 10;
  config.nc.roi_margin_px = -1;
  EXPECT_THAT([&] { MakeMatcher(config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("NcConfig: roi_margin_px must be >= 0, got -1")));
}

}  // namespace
}  // namespace svr::synthesis
