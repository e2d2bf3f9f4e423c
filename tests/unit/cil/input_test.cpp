// CropAndResize and ToChwUnitFloat (svr/cil/input.h): the crop keeps exactly rows [40, 216),
// the output is 88 x 200 RGB, wrong sizes, channel counts and depths are refused with the size
// received; the float conversion is channel-major in [0, 1].

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "svr/cil/input.h"

namespace svr::cil {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

cv::Mat Camera(const cv::Vec3b& colour = {10, 20, 30}) {
  return cv::Mat(kCameraHeight, kCameraWidth, CV_8UC3, cv::Scalar(colour[0], colour[1], colour[2]));
}

TEST(CropAndResize, GivesTheNetworkInputSize) {
  const cv::Mat input = CropAndResize(Camera());
  EXPECT_EQ(input.cols, kInputWidth);
  EXPECT_EQ(input.rows, kInputHeight);
  EXPECT_EQ(input.type(), CV_8UC3);
  EXPECT_EQ(input.at<cv::Vec3b>(40, 100), cv::Vec3b(10, 20, 30));
}

TEST(CropAndResize, KeepsExactlyTheCropRows) {
  // White outside rows [40, 216), black inside: any white in the output means the crop or the
  // resize read a row it should not have.
  cv::Mat camera = Camera({255, 255, 255});
  camera.rowRange(kCropTop, kCropTop + kCropHeight).setTo(cv::Scalar(0, 0, 0));
  const cv::Mat input = CropAndResize(camera);
  EXPECT_EQ(cv::countNonZero(input.reshape(1)), 0);
  // One white row just inside each edge of the crop shows in the first and last output rows
  // (each output row averages two camera rows, so at half intensity).
  camera.row(kCropTop).setTo(cv::Scalar(255, 255, 255));
  camera.row(kCropTop + kCropHeight - 1).setTo(cv::Scalar(255, 255, 255));
  const cv::Mat edges = CropAndResize(camera);
  EXPECT_NEAR(edges.at<cv::Vec3b>(0, 100)[0], 128, 1);
  EXPECT_NEAR(edges.at<cv::Vec3b>(kInputHeight - 1, 100)[0], 128, 1);
  EXPECT_EQ(edges.at<cv::Vec3b>(1, 100)[0], 0);
}

TEST(CropAndResize, KeepsTheChannelOrder) {
  const cv::Mat input = CropAndResize(Camera({200, 0, 0}));
  EXPECT_EQ(input.at<cv::Vec3b>(10, 10), cv::Vec3b(200, 0, 0));
}

TEST(CropAndResize, RefusesAnotherSizeNamingIt) {
  const cv::Mat large(480, 640, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THAT([&] { CropAndResize(large); },
              ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("320 x 240"), HasSubstr("got 640 x 480"))));
  const cv::Mat already_small(kInputHeight, kInputWidth, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THAT([&] { CropAndResize(already_small); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("got 200 x 88")));
}

TEST(CropAndResize, RefusesAnotherChannelCountOrDepth) {
  const cv::Mat grey(kCameraHeight, kCameraWidth, CV_8UC1, cv::Scalar::all(0));
  EXPECT_THAT([&] { CropAndResize(grey); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("got 320 x 240 with 1 channel(s)")));
  const cv::Mat rgba(kCameraHeight, kCameraWidth, CV_8UC4, cv::Scalar::all(0));
  EXPECT_THAT([&] { CropAndResize(rgba); }, ThrowsMessage<std::invalid_argument>(HasSubstr("4 channel(s)")));
  const cv::Mat floats(kCameraHeight, kCameraWidth, CV_32FC3, cv::Scalar::all(0));
  EXPECT_THAT([&] { CropAndResize(floats); }, ThrowsMessage<std::invalid_argument>(HasSubstr("CV_32F")));
  EXPECT_THROW(CropAndResize(cv::Mat()), std::invalid_argument);
}

TEST(ToChwUnitFloat, IsChannelMajorInZeroToOne) {
  cv::Mat input(kInputHeight, kInputWidth, CV_8UC3, cv::Scalar(255, 0, 51));
  input.at<cv::Vec3b>(2, 7) = cv::Vec3b(0, 102, 255);
  const std::vector<float> chw = ToChwUnitFloat(input);
  ASSERT_EQ(chw.size(), static_cast<std::size_t>(kInputFloatCount));
  constexpr int kPlane = kInputHeight * kInputWidth;
  EXPECT_FLOAT_EQ(chw[0], 1.0F);
  EXPECT_FLOAT_EQ(chw[kPlane], 0.0F);
  EXPECT_FLOAT_EQ(chw[2 * kPlane], 0.2F);  // 51 / 255
  const int pixel = 2 * kInputWidth + 7;
  EXPECT_FLOAT_EQ(chw[pixel], 0.0F);
  EXPECT_FLOAT_EQ(chw[kPlane + pixel], 0.4F);  // 102 / 255
  EXPECT_FLOAT_EQ(chw[2 * kPlane + pixel], 1.0F);
}

TEST(ToChwUnitFloat, ReadsARegionOfALargerImage) {
  // A non-continuous Mat: each row must be read from its own start.
  cv::Mat wide(kInputHeight, kInputWidth + 10, CV_8UC3, cv::Scalar(0, 0, 0));
  wide.colRange(5, 5 + kInputWidth).setTo(cv::Scalar(255, 255, 255));
  const std::vector<float> chw = ToChwUnitFloat(wide.colRange(5, 5 + kInputWidth));
  for (const float value : chw) ASSERT_FLOAT_EQ(value, 1.0F);
}

TEST(ToChwUnitFloat, RefusesACameraImage) {
  EXPECT_THAT([&] { ToChwUnitFloat(Camera()); },
              ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("ToChwUnitFloat"), HasSubstr("200 x 88"),
                                                         HasSubstr("got 320 x 240"))));
}

}  // namespace
}  // namespace svr::cil
