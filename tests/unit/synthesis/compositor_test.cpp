// Compositing: the object lands exactly where the warped mask says (and nowhere else), the
// feather stays inside the mask, nearer real surfaces occlude, exposure matching, bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "svr/synthesis/compositor.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const cv::Vec3b kObjectColour(200, 30, 10);
const cv::Rect kObject(100, 80, 60, 40);     // in the virtual image
const cv::Matx33d kShift(1, 0, 7, 0, 1, -3, 0, 0, 1);  // integer, so edges stay on pixels
const cv::Rect kWarpedObject(107, 77, 60, 40);

struct Images {
  cv::Mat real;
  cv::Mat virtual_rgb;
  cv::Mat mask;
};

Images MakeImages() {
  Images im;
  im.real.create(240, 320, CV_8UC3);
  cv::RNG rng(4);
  rng.fill(im.real, cv::RNG::UNIFORM, 0, 256);
  im.virtual_rgb = cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  im.virtual_rgb(kObject).setTo(cv::Scalar(kObjectColour[0], kObjectColour[1], kObjectColour[2]));
  im.mask = cv::Mat::zeros(240, 320, CV_8UC1);
  im.mask(kObject).setTo(255);
  return im;
}

TEST(Composite, PutsTheObjectExactlyWhereTheWarpedMaskSays) {
  const Images im = MakeImages();
  CompositorConfig hard;
  hard.feather_px = 0;
  const CompositeResult r = Composite(im.real, im.virtual_rgb, im.mask, kShift, hard);
  int wrong = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      const bool inside = kWarpedObject.contains({x, y});
      const cv::Vec3b expected = inside ? kObjectColour : im.real.at<cv::Vec3b>(y, x);
      if (r.ar_rgb.at<cv::Vec3b>(y, x) != expected) ++wrong;
      if ((r.object_mask.at<std::uint8_t>(y, x) != 0) != inside) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(Composite, FeathersInwardsOnly) {
  const Images im = MakeImages();
  CompositorConfig soft;
  soft.feather_px = 2.0;
  const CompositeResult r = Composite(im.real, im.virtual_rgb, im.mask, kShift, soft);
  // Outside the warped mask: the real image untouched. Two pixels inside: the object.
  // The edge pixel: alpha = 1 / 2 (distance 1 over 2 px), between the two.
  cv::Mat outside_mask(240, 320, CV_8UC1, cv::Scalar(255));
  outside_mask(kWarpedObject).setTo(0);
  cv::Mat difference;
  cv::absdiff(r.ar_rgb, im.real, difference);
  EXPECT_EQ(cv::norm(difference, cv::NORM_INF, outside_mask), 0.0);
  const cv::Rect inner(kWarpedObject.x + 2, kWarpedObject.y + 2, kWarpedObject.width - 4, kWarpedObject.height - 4);
  cv::Mat object_region = r.ar_rgb(inner).reshape(1);
  cv::Mat expected(inner.size(), CV_8UC3, cv::Scalar(kObjectColour[0], kObjectColour[1], kObjectColour[2]));
  EXPECT_EQ(cv::norm(object_region, expected.reshape(1), cv::NORM_INF), 0.0);
  const cv::Point edge(kWarpedObject.x, kWarpedObject.y + 20);
  const cv::Vec3b real = im.real.at<cv::Vec3b>(edge);
  const cv::Vec3b got = r.ar_rgb.at<cv::Vec3b>(edge);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], 0.5 * kObjectColour[c] + 0.5 * real[c], 1.0);
  // The mask reported is the warped mask.
  EXPECT_EQ(cv::countNonZero(r.object_mask), kWarpedObject.area());
  EXPECT_EQ(cv::countNonZero(r.object_mask(kWarpedObject)), kWarpedObject.area());
}

TEST(Composite, NearerRealSurfacesOccludeTheObject) {
  const Images im = MakeImages();
  cv::Mat virtual_depth(240, 320, CV_32FC1, cv::Scalar(3.0F));
  virtual_depth(kObject).setTo(1.0F);
  cv::Mat real_depth(240, 320, CV_32FC1, cv::Scalar(3.0F));
  real_depth(cv::Rect(0, 0, 130, 240)).setTo(0.5F);  // a post nearer than the object, left
  real_depth(cv::Rect(150, 0, 5, 240)).setTo(0.0F);  // unknown depth: does not occlude
  CompositorConfig hard;
  hard.feather_px = 0;
  const CompositeResult r =
      Composite(im.real, im.virtual_rgb, im.mask, kShift, hard, real_depth, virtual_depth);
  // The object spans x in [107, 167): [107, 130) occluded.
  EXPECT_EQ(cv::countNonZero(r.object_mask), (167 - 130) * 40);
  EXPECT_EQ(r.ar_rgb.at<cv::Vec3b>(90, 120), im.real.at<cv::Vec3b>(90, 120));
  EXPECT_EQ(r.ar_rgb.at<cv::Vec3b>(90, 140), kObjectColour);
  EXPECT_EQ(r.ar_rgb.at<cv::Vec3b>(90, 152), kObjectColour);
}

TEST(Composite, MatchesTheObjectToTheRealExposure) {
  Images im = MakeImages();
  im.real = cv::Mat(240, 320, CV_8UC3, cv::Scalar(45, 45, 45));  // half the virtual 90
  CompositorConfig config;
  config.feather_px = 0;
  config.match_exposure = true;
  const CompositeResult r = Composite(im.real, im.virtual_rgb, im.mask, kShift, config);
  const cv::Vec3b got = r.ar_rgb.at<cv::Vec3b>(kWarpedObject.y + 10, kWarpedObject.x + 10);
  EXPECT_EQ(got, cv::Vec3b(100, 15, 5));
}

TEST(Composite, RejectsBadInputWithClearMessages) {
  const Images im = MakeImages();
  const CompositorConfig c;
  EXPECT_THAT([&] { Composite(cv::Mat(), im.virtual_rgb, im.mask, kShift, c); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("Composite: real_rgb is empty")));
  EXPECT_THAT([&] { Composite(im.real, im.virtual_rgb(cv::Rect(0, 0, 160, 120)).clone(), im.mask, kShift, c); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_mask is 320x240 but virtual_rgb is 160x120")));
  EXPECT_THAT([&] { Composite(im.real, im.virtual_rgb, cv::Mat(240, 320, CV_16UC1), kShift, c); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_mask must be CV_8UC1, got CV_16UC1")));
  EXPECT_THAT([&] { Composite(im.real, im.virtual_rgb, im.mask, cv::Matx33d::zeros(), c); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("H_real_virtual must be finite and invertible")));
  EXPECT_THAT([&] { Composite(im.real, im.virtual_rgb, im.mask, kShift, c, cv::Mat(240, 320, CV_32FC1)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_depth is empty")));
  CompositorConfig bad;
  bad.feather_px = -1;
  EXPECT_THAT([&] { Composite(im.real, im.virtual_rgb, im.mask, kShift, bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("feather_px must be finite and >= 0, got -1")));
}

}  // namespace
}  // namespace svr::synthesis
