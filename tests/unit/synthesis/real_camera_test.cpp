// RealCamera: a CameraInfo with the same pinhole changes nothing, a different one is taken once
// for the worker, an invalid one is refused; the size checks of real and virtual images.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "svr/synthesis/real_camera.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

MountedCamera Vga() {
  MountedCamera k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 457.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

TEST(SamePinhole, ComparesSizeFocalLengthsAndPrincipalPointOnly) {
  const MountedCamera a;
  MountedCamera b = a;
  b.k1 = 0.1;  // distortion and mount are not a CameraInfo update's
  b.X_base_camera.translation().x() = 1.0;
  EXPECT_TRUE(SamePinhole(a, b));
  b.cy += 0.5;
  EXPECT_FALSE(SamePinhole(a, b));
}

TEST(RealCamera, TheSamePinholeChangesNothing) {
  RealCamera camera{MountedCamera()};
  EXPECT_FALSE(camera.Receive(MountedCamera()));
  EXPECT_FALSE(camera.TakeUpdate());
  EXPECT_EQ(camera.image_size(), cv::Size(320, 240));  // MountedCamera' defaults
}

TEST(RealCamera, ANewPinholeIsTakenAndHandedToTheWorkerOnce) {
  RealCamera camera{MountedCamera()};
  ASSERT_TRUE(camera.Receive(Vga()));
  EXPECT_EQ(camera.image_size(), cv::Size(640, 480));
  EXPECT_DOUBLE_EQ(camera.intrinsics().fx, 457.0);
  const std::optional<MountedCamera> update = camera.TakeUpdate();
  ASSERT_TRUE(update);
  EXPECT_EQ(update->width, 640);
  EXPECT_FALSE(camera.TakeUpdate());
  EXPECT_FALSE(camera.Receive(Vga()));  // again: no change
}

TEST(RealCamera, RefusesInvalidIntrinsicsAndKeepsTheCurrentOnes) {
  RealCamera camera{MountedCamera()};
  MountedCamera bad = Vga();
  bad.fx = -1;
  EXPECT_THAT([&] { camera.Receive(bad); }, ThrowsMessage<std::invalid_argument>(HasSubstr("fx must be finite and > 0")));
  EXPECT_EQ(camera.image_size(), cv::Size(320, 240));
  EXPECT_FALSE(camera.TakeUpdate());
}

TEST(RequireRealImageSize, AcceptsTheCameraSizeAndNamesBothSizesOtherwise) {
  EXPECT_NO_THROW(RequireRealImageSize(cv::Mat(240, 320, CV_8UC3), cv::Size(320, 240), "real image"));
  EXPECT_THAT([] { RequireRealImageSize(cv::Mat(120, 160, CV_8UC3), cv::Size(320, 240), "real image"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("real image is 160x120, the camera 320x240")));
}

TEST(RequireVirtualImageSize, AcceptsAnOverscanMarginAndSaysWhyNotOtherwise) {
  EXPECT_NO_THROW(RequireVirtualImageSize(cv::Mat(240, 320, CV_16UC1), cv::Size(320, 240), "virtual instances"));
  EXPECT_NO_THROW(RequireVirtualImageSize(cv::Mat(304, 384, CV_8UC3), cv::Size(320, 240), "virtual image"));
  EXPECT_THAT([] { RequireVirtualImageSize(cv::Mat(120, 160, CV_8UC3), cv::Size(320, 240), "virtual image"); },
              ThrowsMessage<std::invalid_argument>(AllOf(::testing::StartsWith("virtual image: "),
                                                         HasSubstr("(the camera's)"))));
}

TEST(DescribePinhole, GivesSizeFocalLengthsAndPrincipalPointToATenthOfAPixel) {
  MountedCamera k = Vga();
  k.fx = 457.04;
  EXPECT_EQ(DescribePinhole(k), "640x480, fx 457.0 fy 457.0 cx 319.5 cy 239.5");
}

}  // namespace
}  // namespace svr::synthesis
