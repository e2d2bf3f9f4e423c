// The robust perspective transform: exact recovery despite outliers, every sanity check
// rejecting what it should, and the fallbacks (previous good transform while recent, then
// identity), each reported.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "svr/synthesis/robust_transform.h"

namespace svr::synthesis {
namespace {

const cv::Size kImage(320, 240);

Correspondences GridThrough(const cv::Matx33d& H, int n = 10) {
  Correspondences out;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const cv::Point2f v(10.0F + 300.0F * i / (n - 1), 10.0F + 220.0F * j / (n - 1));
      const cv::Vec3d r = H * cv::Vec3d(v.x, v.y, 1);
      out.push_back({v, cv::Point2f(static_cast<float>(r[0] / r[2]), static_cast<float>(r[1] / r[2])), 1});
    }
  }
  return out;
}

TEST(EstimatePerspectiveTransform, RecoversAHomographyThroughThirtyPercentOutliers) {
  const cv::Matx33d H(1.01, 0.004, 3.5, -0.003, 0.995, -2.25, 1e-5, -2e-5, 1);
  Correspondences matches = GridThrough(H);
  cv::RNG rng(1);
  for (int i = 0; i < 30; ++i) {
    matches[static_cast<std::size_t>(i * 3)].real_px += cv::Point2f(rng.uniform(-40.F, 40.F), rng.uniform(-40.F, 40.F));
  }
  const TransformEstimate e = EstimatePerspectiveTransform(matches, kImage, TransformConfig{});
  ASSERT_TRUE(e.accepted) << ToString(e.rejection);
  EXPECT_GE(e.inliers, 70);
  EXPECT_LE(e.inliers, 75);  // the displaced ones (a few may land within 2 px by chance)
  const cv::Matx33d normalised = e.H_real_virtual * (1.0 / e.H_real_virtual(2, 2));
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(normalised.val[k], H.val[k], 1e-3 * std::max(1.0, std::abs(H.val[k])));
}

TEST(EstimatePerspectiveTransform, SimilarityModelRecoversASimilarityThroughOutliers) {
  // A roll of 0.004 rad, 1 % scale and a shift: what colocation errors do to the image.
  const cv::Matx33d S(1.01 * std::cos(0.004), 1.01 * std::sin(0.004), 3.5, -1.01 * std::sin(0.004),
                      1.01 * std::cos(0.004), -2.25, 0, 0, 1);
  Correspondences matches = GridThrough(S);
  cv::RNG rng(2);
  for (int i = 0; i < 30; ++i) {
    matches[static_cast<std::size_t>(i * 3)].real_px += cv::Point2f(rng.uniform(-40.F, 40.F), rng.uniform(-40.F, 40.F));
  }
  const TransformEstimate e =
      EstimatePerspectiveTransform(matches, kImage, TransformConfig{}, TransformModel::kSimilarity);
  ASSERT_TRUE(e.accepted) << ToString(e.rejection);
  EXPECT_GE(e.inliers, 70);
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(e.H_real_virtual.val[k], S.val[k], 1e-3 * std::max(1.0, std::abs(S.val[k])));
  EXPECT_EQ(e.H_real_virtual(2, 0), 0.0);  // no perspective terms at all
  EXPECT_EQ(e.H_real_virtual(2, 1), 0.0);
}

TEST(EstimatePerspectiveTransform, FromMatchesInABandSimilarityExtrapolatesWhereAHomographyCannot) {
  // MAAF's RoI on the road: the texture is a band near the horizon. Matches of a similarity
  // with 0.5 px of noise in a band 140 x 16 px leave a homography's perspective terms free;
  // far from the band (the image corners) they move the image by pixels.
  const cv::Matx33d S(0.998, 0.004, 3.6, -0.004, 0.998, -2.4, 0, 0, 1);
  cv::RNG rng(3);
  Correspondences band;
  for (int i = 0; i < 60; ++i) {
    const cv::Point2f v(rng.uniform(90.F, 230.F), rng.uniform(100.F, 116.F));
    const cv::Vec3d r = S * cv::Vec3d(v.x, v.y, 1);
    band.push_back({v, cv::Point2f(static_cast<float>(r[0] + rng.gaussian(0.5)), static_cast<float>(r[1] + rng.gaussian(0.5))), 1});
  }
  const auto worst_corner_error = [&](const cv::Matx33d& H) {
    double worst = 0;
    for (const cv::Vec3d& c : {cv::Vec3d(0, 0, 1), cv::Vec3d(319, 0, 1), cv::Vec3d(319, 239, 1), cv::Vec3d(0, 239, 1)}) {
      const cv::Vec3d a = H * c;
      const cv::Vec3d b = S * c;
      worst = std::max(worst, std::hypot(a[0] / a[2] - b[0] / b[2], a[1] / a[2] - b[1] / b[2]));
    }
    return worst;
  };
  const TransformEstimate similarity =
      EstimatePerspectiveTransform(band, kImage, TransformConfig{}, TransformModel::kSimilarity);
  const TransformEstimate homography =
      EstimatePerspectiveTransform(band, kImage, TransformConfig{}, TransformModel::kHomography);
  ASSERT_TRUE(similarity.accepted) << ToString(similarity.rejection);
  ASSERT_GE(homography.inliers, 15);  // a fit was made; how far it extrapolates is the point
  const double similarity_px = worst_corner_error(similarity.H_real_virtual);
  const double homography_px = worst_corner_error(homography.H_real_virtual);
  EXPECT_LT(similarity_px, 2.5);
  EXPECT_GT(homography_px, 2 * similarity_px) << "similarity " << similarity_px << " px, homography " << homography_px;
}

TEST(EstimatePerspectiveTransform, RejectsTooFewMatches) {
  const Correspondences few(GridThrough(cv::Matx33d::eye(), 3));  // 9 < 15
  const TransformEstimate e = EstimatePerspectiveTransform(few, kImage, TransformConfig{});
  EXPECT_FALSE(e.accepted);
  EXPECT_EQ(e.rejection, TransformRejection::kTooFewMatches);
}

TEST(EstimatePerspectiveTransform, RejectsAnIllConditionedWarp) {
  // Squash x to a fifth: consistent data, but the normalised condition number is 5 > 4.
  const TransformEstimate e =
      EstimatePerspectiveTransform(GridThrough(cv::Matx33d(0.2, 0, 128, 0, 1, 0, 0, 0, 1)), kImage, TransformConfig{});
  EXPECT_EQ(e.rejection, TransformRejection::kIllConditioned);
  EXPECT_NEAR(e.condition, 5.0, 1e-3);
}

TEST(EstimatePerspectiveTransform, RejectsAShiftFarBeyondColocationErrors) {
  // 80 px is 0.2 of the diagonal (400 px) > 0.15.
  const TransformEstimate e =
      EstimatePerspectiveTransform(GridThrough(cv::Matx33d(1, 0, 80, 0, 1, 0, 0, 0, 1)), kImage, TransformConfig{});
  EXPECT_EQ(e.rejection, TransformRejection::kExcessiveDistortion);
  EXPECT_NEAR(e.max_corner_shift_px, 80, 1e-3);
}

TEST(EstimatePerspectiveTransform, RejectsAWarpThatChangesTheAreaTooMuch) {
  // A 1.25 zoom about the centre: corners move 50 px (< 60) but the area grows by
  // log(1.5625) = 0.45 > 0.3.
  const cv::Matx33d zoom(1.25, 0, -0.25 * 159.5, 0, 1.25, -0.25 * 119.5, 0, 0, 1);
  const TransformEstimate e = EstimatePerspectiveTransform(GridThrough(zoom), kImage, TransformConfig{});
  EXPECT_EQ(e.rejection, TransformRejection::kExcessiveDistortion);
}

TEST(EstimatePerspectiveTransform, RejectsRandomMatches) {
  Correspondences noise;
  cv::RNG rng(2);
  for (int i = 0; i < 100; ++i) {
    noise.push_back({cv::Point2f(rng.uniform(0.F, 320.F), rng.uniform(0.F, 240.F)),
                     cv::Point2f(rng.uniform(0.F, 320.F), rng.uniform(0.F, 240.F)), 1});
  }
  const TransformEstimate e = EstimatePerspectiveTransform(noise, kImage, TransformConfig{});
  EXPECT_FALSE(e.accepted);
}

TEST(EstimatePerspectiveTransform, RejectsBadArguments) {
  EXPECT_THAT([] { EstimatePerspectiveTransform({}, cv::Size(0, 240), TransformConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("image size must be positive, got 0x240")));
  TransformConfig bad;
  bad.min_inliers = 3;
  EXPECT_THAT([&] { EstimatePerspectiveTransform({}, kImage, bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("TransformConfig: min_inliers must be >= 4, got 3")));
}

TEST(TransformTracker, FallsBackToThePreviousTransformWhileRecentThenToIdentity) {
  TransformTracker tracker(2);
  TransformEstimate rejected;  // default: not accepted
  auto d = tracker.Update(rejected);
  EXPECT_EQ(d.source, TransformSource::kIdentity);  // nothing good yet
  EXPECT_EQ(d.H_real_virtual, cv::Matx33d::eye());

  TransformEstimate good;
  good.accepted = true;
  good.rejection = TransformRejection::kAccepted;
  good.H_real_virtual = cv::Matx33d(1, 0, 4, 0, 1, -1, 0, 0, 1);
  d = tracker.Update(good);
  EXPECT_EQ(d.source, TransformSource::kEstimated);
  EXPECT_EQ(d.H_real_virtual, good.H_real_virtual);
  for (int i = 0; i < 2; ++i) {
    d = tracker.Update(rejected);
    EXPECT_EQ(d.source, TransformSource::kPreviousTransform) << i;
    EXPECT_EQ(d.H_real_virtual, good.H_real_virtual);
  }
  d = tracker.Update(rejected);  // a third rejected frame: too old
  EXPECT_EQ(d.source, TransformSource::kIdentity);
  EXPECT_EQ(d.H_real_virtual, cv::Matx33d::eye());

  tracker.Update(good);
  tracker.Reset();
  EXPECT_EQ(tracker.Update(rejected).source, TransformSource::kIdentity);
  EXPECT_THAT([] { TransformTracker t(-1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("max_fallback_age_frames must be >= 0, got -1")));
}

TEST(TransformNames, AreStable) {
  EXPECT_EQ(ToString(TransformSource::kPreviousTransform), "previous_transform");
  EXPECT_EQ(ToString(TransformSource::kIdentity), "identity");
  EXPECT_EQ(ToString(TransformRejection::kExcessiveDistortion), "excessive_distortion");
  for (TransformModel m : {TransformModel::kHomography, TransformModel::kSimilarity}) {
    EXPECT_EQ(TransformModelFromString(ToString(m)), m);
  }
  EXPECT_EQ(ToString(TransformModel::kSimilarity), "similarity");
  EXPECT_THAT([] { TransformModelFromString("affine"); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("must be homography or similarity, got 'affine'")));
}

}  // namespace
}  // namespace svr::synthesis
