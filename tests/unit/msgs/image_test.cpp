#include "svr/msgs/image.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

sensor_msgs::msg::Image MakeImage(const std::string& encoding, std::uint32_t width,
                                  std::uint32_t height, std::uint32_t step,
                                  std::vector<std::uint8_t> data, std::uint8_t is_bigendian = 0) {
  sensor_msgs::msg::Image image;
  image.encoding(encoding);
  image.width(width);
  image.height(height);
  image.step(step);
  image.is_bigendian(is_bigendian);
  image.data(std::move(data));
  return image;
}

std_msgs::msg::Header MakeHeader() {
  std_msgs::msg::Header header;
  header.frame_id("camera_optical");
  header.stamp().sec(42);
  header.stamp().nanosec(7);
  return header;
}

TEST(CvTypeForEncoding, MapsEverySupportedEncoding) {
  EXPECT_EQ(CvTypeForEncoding("rgb8"), CV_8UC3);
  EXPECT_EQ(CvTypeForEncoding("bgr8"), CV_8UC3);
  EXPECT_EQ(CvTypeForEncoding("rgba8"), CV_8UC4);
  EXPECT_EQ(CvTypeForEncoding("bgra8"), CV_8UC4);
  EXPECT_EQ(CvTypeForEncoding("mono8"), CV_8UC1);
  EXPECT_EQ(CvTypeForEncoding("mono16"), CV_16UC1);
  EXPECT_EQ(CvTypeForEncoding("8UC1"), CV_8UC1);
  EXPECT_EQ(CvTypeForEncoding("8UC3"), CV_8UC3);
  EXPECT_EQ(CvTypeForEncoding("8UC4"), CV_8UC4);
  EXPECT_EQ(CvTypeForEncoding("16UC1"), CV_16UC1);
  EXPECT_EQ(CvTypeForEncoding("32FC1"), CV_32FC1);
}

TEST(CvTypeForEncoding, RejectsUnknownEncodingListingSupportedOnes) {
  EXPECT_THAT([] { CvTypeForEncoding("yuv422"); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "Image: encoding 'yuv422' is not supported (supported: rgb8, bgr8, rgba8")));
}

TEST(ToCvMat, DropsRowPaddingOfPaddedStep) {
  // 2 x 2 bgr8, rows of 6 pixel bytes padded to step 8 with 0xEE.
  const auto image = MakeImage("bgr8", 2, 2, 8,
                               {1, 2, 3, 4, 5, 6, 0xEE, 0xEE,  //
                                7, 8, 9, 10, 11, 12, 0xEE, 0xEE});
  const cv::Mat mat = ToCvMat(image);
  ASSERT_EQ(mat.type(), CV_8UC3);
  ASSERT_EQ(mat.rows, 2);
  ASSERT_EQ(mat.cols, 2);
  EXPECT_TRUE(mat.isContinuous());
  EXPECT_EQ(mat.at<cv::Vec3b>(0, 1), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(mat.at<cv::Vec3b>(1, 0), cv::Vec3b(7, 8, 9));
  EXPECT_EQ(mat.at<cv::Vec3b>(1, 1), cv::Vec3b(10, 11, 12));
}

TEST(ToCvMat, CopiesSoTheMatOutlivesTheMessage) {
  auto image = MakeImage("mono8", 2, 1, 2, {10, 20});
  const cv::Mat mat = ToCvMat(image);
  image.data()[0] = 99;
  image.data().clear();
  image.data().shrink_to_fit();
  EXPECT_EQ(mat.at<std::uint8_t>(0, 0), 10);
  EXPECT_EQ(mat.at<std::uint8_t>(0, 1), 20);
}

TEST(ToCvMat, SwapsBigEndianMono16IntoHostOrder) {
  // Big-endian 0x0102 = 258 and 0x0A0B = 2571.
  const auto image = MakeImage("mono16", 2, 1, 4, {0x01, 0x02, 0x0A, 0x0B}, /*is_bigendian=*/1);
  const cv::Mat mat = ToCvMat(image);
  ASSERT_EQ(mat.type(), CV_16UC1);
  EXPECT_EQ(mat.at<std::uint16_t>(0, 0), 258);
  EXPECT_EQ(mat.at<std::uint16_t>(0, 1), 2571);
}

TEST(ToCvMat, ReadsLittleEndianMono16AsIs) {
  // Little-endian bytes 01 02 = 0x0201 = 513.
  const auto image = MakeImage("16UC1", 1, 1, 2, {0x01, 0x02}, /*is_bigendian=*/0);
  EXPECT_EQ(ToCvMat(image).at<std::uint16_t>(0, 0), 513);
}

TEST(ToCvMat, SwapsBigEndianFloatWithPaddedStep) {
  // 1.0f is 0x3F800000, -2.0f is 0xC0000000; one row of 2 floats padded to step 12.
  const auto image = MakeImage("32FC1", 2, 1, 12,
                               {0x3F, 0x80, 0, 0, 0xC0, 0, 0, 0, 0xEE, 0xEE, 0xEE, 0xEE},
                               /*is_bigendian=*/1);
  const cv::Mat mat = ToCvMat(image);
  EXPECT_EQ(mat.at<float>(0, 0), 1.0f);
  EXPECT_EQ(mat.at<float>(0, 1), -2.0f);
}

TEST(ToCvMat, IgnoresBytesBeyondStepTimesHeight) {
  const auto image = MakeImage("mono8", 2, 1, 2, {1, 2, 3, 4});
  const cv::Mat mat = ToCvMat(image);
  EXPECT_EQ(mat.total(), 2u);
  EXPECT_EQ(mat.at<std::uint8_t>(0, 1), 2);
}

TEST(ToCvMat, RejectsTruncatedData) {
  // 3 rows of step 4 need 12 bytes.
  const auto image = MakeImage("mono8", 4, 3, 4, std::vector<std::uint8_t>(11, 0));
  EXPECT_THAT([&] { ToCvMat(image); },
              ThrowsMessage<ConversionError>(HasSubstr("Image: data size 11 < step 4 * height 3")));
}

TEST(ToCvMat, RejectsStepShorterThanARow) {
  const auto image = MakeImage("rgb8", 2, 1, 5, std::vector<std::uint8_t>(5, 0));
  EXPECT_THAT([&] { ToCvMat(image); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Image: step 5 < width 2 * 3 bytes per pixel (rgb8)")));
}

TEST(ToCvMat, RejectsEmptyImage) {
  const auto image = MakeImage("mono8", 0, 2, 0, {});
  EXPECT_THAT([&] { ToCvMat(image); },
              ThrowsMessage<ConversionError>(HasSubstr("Image: width 0 x height 2 is empty")));
}

TEST(ToCvMat, RejectsUnknownEncoding) {
  const auto image = MakeImage("bayer_rggb8", 2, 2, 2, std::vector<std::uint8_t>(4, 0));
  EXPECT_THAT([&] { ToCvMat(image); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Image: encoding 'bayer_rggb8' is not supported")));
}

TEST(ToImageMsg, WritesTightlyPackedHostOrderImage) {
  cv::Mat mat(2, 3, CV_8UC3);
  for (int i = 0; i < 18; ++i) mat.data[i] = static_cast<std::uint8_t>(i);
  const auto image = ToImageMsg(mat, "rgb8", MakeHeader());
  EXPECT_EQ(image.header().frame_id(), "camera_optical");
  EXPECT_EQ(image.header().stamp().sec(), 42);
  EXPECT_EQ(image.header().stamp().nanosec(), 7u);
  EXPECT_EQ(image.encoding(), "rgb8");
  EXPECT_EQ(image.width(), 3u);
  EXPECT_EQ(image.height(), 2u);
  EXPECT_EQ(image.step(), 9u);  // 3 pixels * 3 bytes
  EXPECT_EQ(image.is_bigendian(), 0);
  ASSERT_EQ(image.data().size(), 18u);
  EXPECT_EQ(image.data()[17], 17);
}

TEST(ToImageMsg, PacksTheRowsOfANonContinuousRoi) {
  cv::Mat full(3, 4, CV_8UC1);
  for (int i = 0; i < 12; ++i) full.data[i] = static_cast<std::uint8_t>(i);
  const cv::Mat roi = full(cv::Rect(1, 1, 2, 2));  // rows 1-2, columns 1-2
  ASSERT_FALSE(roi.isContinuous());
  const auto image = ToImageMsg(roi, "mono8", MakeHeader());
  EXPECT_EQ(image.step(), 2u);
  EXPECT_THAT(image.data(), ElementsAre(5, 6, 9, 10));
}

TEST(ToImageMsg, RoundTripsMono16ThroughToCvMat) {
  cv::Mat mat(2, 2, CV_16UC1);
  mat.at<std::uint16_t>(0, 0) = 0;
  mat.at<std::uint16_t>(0, 1) = 1;
  mat.at<std::uint16_t>(1, 0) = 4096;
  mat.at<std::uint16_t>(1, 1) = 65535;
  const auto image = ToImageMsg(mat, "mono16", MakeHeader());
  EXPECT_EQ(image.step(), 4u);
  const cv::Mat back = ToCvMat(image);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(back != mat), 0);
}

TEST(ToImageMsg, RejectsMatTypeThatDoesNotMatchEncoding) {
  const cv::Mat mat(2, 2, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THAT([&] { ToImageMsg(mat, "mono8", MakeHeader()); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "Image: cv::Mat type CV_8UC3 does not match encoding 'mono8' (CV_8UC1)")));
}

TEST(ToImageMsg, RejectsEmptyMat) {
  EXPECT_THAT([] { ToImageMsg(cv::Mat(), "mono8", MakeHeader()); },
              ThrowsMessage<ConversionError>(HasSubstr("Image: cv::Mat is empty (encoding 'mono8')")));
}

TEST(ToImageMsg, RejectsMatOfMoreThanTwoDimensions) {
  const int sizes[] = {2, 2, 2};
  const cv::Mat cube(3, sizes, CV_8UC1, cv::Scalar::all(0));
  EXPECT_THAT([&] { ToImageMsg(cube, "mono8", MakeHeader()); },
              ThrowsMessage<ConversionError>(HasSubstr("Image: cv::Mat has 3 dimensions, expected 2")));
}

TEST(ToImageMsg, RejectsUnknownEncoding) {
  const cv::Mat mat(1, 1, CV_8UC1, cv::Scalar::all(0));
  EXPECT_THAT([&] { ToImageMsg(mat, "jpeg", MakeHeader()); },
              ThrowsMessage<ConversionError>(HasSubstr("Image: encoding 'jpeg' is not supported")));
}

TEST(RgbFromImage, KeepsRgb8AndTurnsBgr8IntoRgb) {
  const cv::Mat rgb(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat from_rgb = RgbFromImage(ToImageMsg(rgb, "rgb8", MakeHeader()), "real image");
  EXPECT_EQ(from_rgb.at<cv::Vec3b>(1, 2), cv::Vec3b(10, 20, 30));
  const cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(30, 20, 10));  // the same colour in B G R
  const cv::Mat from_bgr = RgbFromImage(ToImageMsg(bgr, "bgr8", MakeHeader()), "real image");
  EXPECT_EQ(from_bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
}

TEST(RgbFromImage, RefusesOtherEncodingsNamingTheImage) {
  const cv::Mat gray(2, 3, CV_8UC1, cv::Scalar(90));
  EXPECT_THAT([&] { RgbFromImage(ToImageMsg(gray, "mono8", MakeHeader()), "real image"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("real image must be rgb8 or bgr8, got 'mono8'")));
}

TEST(InstancesAndDepthFromImage, KeepTheirEncodingsAndRefuseOthersNamingTheImage) {
  const cv::Mat instances(2, 3, CV_16UC1, cv::Scalar(7));
  const cv::Mat depth(2, 3, CV_32FC1, cv::Scalar(2.5F));
  EXPECT_EQ(InstancesFromImage(ToImageMsg(instances, "mono16", MakeHeader()), "ids").at<std::uint16_t>(1, 2), 7);
  EXPECT_FLOAT_EQ(DepthFromImage(ToImageMsg(depth, "32FC1", MakeHeader()), "depth").at<float>(0, 1), 2.5F);
  EXPECT_THAT([&] { InstancesFromImage(ToImageMsg(depth, "32FC1", MakeHeader()), "ids"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("ids must be 16UC1, got '32FC1'")));
  EXPECT_THAT([&] { DepthFromImage(ToImageMsg(instances, "16UC1", MakeHeader()), "depth"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("depth must be 32FC1, got '16UC1'")));
}

}  // namespace
}  // namespace svr::msgs
