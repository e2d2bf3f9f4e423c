// The synthesis node's message conversions: images by encoding (bgr8 turned into RGB, wrong
// encodings refused naming them), odometry speed, obstacle ids, CameraInfo into intrinsics
// that keep the mount, and the report message with every field and counter.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "conversions.h"
#include "svr/msgs/conversion_error.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr std::int64_t kStampNs = 1'000'000'000'123;

std_msgs::msg::Header Header() { return msgs::MakeHeader(kStampNs, "camera_optical_frame"); }

TEST(VirtualPartFromImageMsg, DecodesEachPartByItsEncoding) {
  const cv::Mat instances(2, 3, CV_16UC1, cv::Scalar(7));
  const cv::Mat depth(2, 3, CV_32FC1, cv::Scalar(2.5F));
  const cv::Mat rgb(2, 3, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_EQ(VirtualPartFromImageMsg(msgs::ToImageMsg(instances, "16UC1", Header()), VirtualPart::kInstances)
                .at<std::uint16_t>(1, 1),
            7);
  EXPECT_EQ(VirtualPartFromImageMsg(msgs::ToImageMsg(instances, "mono16", Header()), VirtualPart::kInstances).type(),
            CV_16UC1);
  EXPECT_FLOAT_EQ(
      VirtualPartFromImageMsg(msgs::ToImageMsg(depth, "32FC1", Header()), VirtualPart::kDepth).at<float>(0, 2), 2.5F);
  EXPECT_EQ(VirtualPartFromImageMsg(msgs::ToImageMsg(rgb, "rgb8", Header()), VirtualPart::kRgb).type(), CV_8UC3);
}

TEST(VirtualPartFromImageMsg, RefusesAWrongEncodingNamingThePart) {
  const cv::Mat rgb(2, 3, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat instances(2, 3, CV_16UC1, cv::Scalar(7));
  const sensor_msgs::msg::Image rgb_message = msgs::ToImageMsg(rgb, "rgb8", Header());
  EXPECT_THAT([&] { VirtualPartFromImageMsg(rgb_message, VirtualPart::kInstances); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual instances must be 16UC1, got 'rgb8'")));
  EXPECT_THAT([&] { VirtualPartFromImageMsg(rgb_message, VirtualPart::kDepth); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual depth must be 32FC1, got 'rgb8'")));
  EXPECT_THAT([&] { VirtualPartFromImageMsg(msgs::ToImageMsg(instances, "16UC1", Header()), VirtualPart::kRgb); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual image must be rgb8 or bgr8, got '16UC1'")));
}

TEST(ForwardSpeedOf, IsTheTwistsLinearX) {
  nav_msgs::msg::Odometry odom;
  odom.twist().twist().linear().x(1.25);
  odom.twist().twist().linear().y(9.0);
  EXPECT_DOUBLE_EQ(ForwardSpeedOf(odom), 1.25);
}

TEST(InstanceIdsOf, ListsTheObstaclesInstancesInOrder) {
  svr_msgs::msg::ObstacleArray obstacles;
  for (std::uint16_t id : {4, 2, 9}) {
    svr_msgs::msg::Obstacle obstacle;
    obstacle.instance(id);
    obstacles.obstacles().push_back(obstacle);
  }
  EXPECT_THAT(InstanceIdsOf(obstacles), ::testing::ElementsAre(4, 2, 9));
}

TEST(IntrinsicsFromCameraInfo, TakesThePinholeAndKeepsTheMount) {
  geometry::CameraIntrinsics pinhole;
  pinhole.width = 640;
  pinhole.height = 480;
  pinhole.fx = 457.0;
  pinhole.fy = 458.0;
  pinhole.cx = 319.5;
  pinhole.cy = 239.5;
  MountedCamera base;
  base.X_base_camera.translation() = Eigen::Vector3d(0.12, 0, 0.16);
  const MountedCamera k = IntrinsicsFromCameraInfo(msgs::ToCameraInfoMsg(pinhole, Header()), base);
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 457.0);
  EXPECT_DOUBLE_EQ(k.fy, 458.0);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
  EXPECT_DOUBLE_EQ(k.cy, 239.5);
  EXPECT_TRUE(k.X_base_camera.translation().isApprox(Eigen::Vector3d(0.12, 0, 0.16)));
}

TEST(IntrinsicsFromCameraInfo, RefusesAnEmptyCameraInfo) {
  EXPECT_THROW(IntrinsicsFromCameraInfo(sensor_msgs::msg::CameraInfo(), MountedCamera()), msgs::ConversionError);
}

TEST(ToTransformSourceCode, MapsEachSourceToItsConstant) {
  namespace C = svr_msgs::msg::SynthesisReport_Constants;
  EXPECT_EQ(ToTransformSourceCode(TransformSource::kEstimated), C::SOURCE_ESTIMATED);
  EXPECT_EQ(ToTransformSourceCode(TransformSource::kPreviousTransform), C::SOURCE_PREVIOUS_TRANSFORM);
  EXPECT_EQ(ToTransformSourceCode(TransformSource::kIdentity), C::SOURCE_IDENTITY);
  EXPECT_EQ(ToTransformSourceCode(TransformSource::kNotRequested), C::SOURCE_NOT_REQUESTED);
}

TEST(ToSynthesisReportMsg, CarriesTheReportTheHeaderTheOffsetAndTheCounters) {
  SynthesisReport report;
  report.matcher = "nc";
  report.motion_filter_applied = true;
  report.matches_before_filter = 40;
  report.matches_on_objects = 5;
  report.matches_after_filter = 30;
  report.inliers = 25;
  report.transform_model = TransformModel::kSimilarity;
  report.H_real_virtual = cv::Matx33d(1, 0, 3, 0, 1, 4, 0, 0, 1);
  report.transform_source = TransformSource::kPreviousTransform;
  report.rejection = TransformRejection::kTooFewInliers;
  report.overscan_px = 32;
  report.depth_warp_applied = true;
  report.object_warps.push_back(ObjectWarp{7, cv::Matx33d(2, 0, -32, 0, 2, -32, 0, 0, 1)});
  report.roi = MotionRoi{};
  report.roi->center = cv::Point2f(160.0F, 150.0F);
  report.roi->width_px = 100.0;
  report.roi->height_px = 80.0;
  report.roi->shear_rad = 0.25;
  report.times.match_ms = 10;
  report.times.filter_ms = 1;
  report.times.transform_ms = 2;
  report.times.segment_ms = 3;
  report.times.composite_ms = 4;
  report.times.total_ms = 20;
  SynthesisRunStats counts;
  counts.pairing.paired = 11;
  counts.pairing.unpaired_real = 2;
  counts.pairing.unpaired_virtual = 3;
  counts.pairing.out_of_order = 1;
  counts.skipped_busy = 4;
  counts.rejected_input = 5;
  counts.failed = 6;

  const svr_msgs::msg::SynthesisReport message = ToSynthesisReportMsg(report, Header(), 0.004, counts);
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), kStampNs);
  EXPECT_EQ(message.header().frame_id(), "camera_optical_frame");
  EXPECT_DOUBLE_EQ(message.virtual_stamp_offset_ms(), 4.0);
  EXPECT_EQ(message.matcher(), "nc");
  EXPECT_TRUE(message.motion_filter_applied());
  EXPECT_EQ(message.matches_before_filter(), 40U);
  EXPECT_EQ(message.matches_on_objects(), 5U);
  EXPECT_EQ(message.matches_after_filter(), 30U);
  EXPECT_EQ(message.inliers(), 25U);
  EXPECT_EQ(message.transform_model(), "similarity");
  EXPECT_DOUBLE_EQ(message.H_real_virtual()[2], 3.0);  // row-major: (0, 2)
  EXPECT_DOUBLE_EQ(message.H_real_virtual()[5], 4.0);  // (1, 2)
  EXPECT_EQ(message.overscan_px(), 32);
  EXPECT_TRUE(message.depth_warp_applied());
  ASSERT_EQ(message.object_warps().size(), 1U);
  EXPECT_EQ(message.object_warps()[0].instance(), 7);
  EXPECT_DOUBLE_EQ(message.object_warps()[0].H_real_virtual()[0], 2.0);
  EXPECT_DOUBLE_EQ(message.object_warps()[0].H_real_virtual()[5], -32.0);
  EXPECT_EQ(message.transform_source(), svr_msgs::msg::SynthesisReport_Constants::SOURCE_PREVIOUS_TRANSFORM);
  EXPECT_TRUE(message.fallback_used());
  EXPECT_EQ(message.rejection(), "too_few_inliers");
  EXPECT_FLOAT_EQ(message.roi_center_x(), 160.0F);
  EXPECT_FLOAT_EQ(message.roi_center_y(), 150.0F);
  EXPECT_FLOAT_EQ(message.roi_width(), 100.0F);
  EXPECT_FLOAT_EQ(message.roi_height(), 80.0F);
  EXPECT_FLOAT_EQ(message.roi_shear_rad(), 0.25F);
  EXPECT_FLOAT_EQ(message.match_ms(), 10.0F);
  EXPECT_FLOAT_EQ(message.filter_ms(), 1.0F);
  EXPECT_FLOAT_EQ(message.transform_ms(), 2.0F);
  EXPECT_FLOAT_EQ(message.segment_ms(), 3.0F);
  EXPECT_FLOAT_EQ(message.composite_ms(), 4.0F);
  EXPECT_FLOAT_EQ(message.total_ms(), 20.0F);
  EXPECT_EQ(message.paired(), 11U);
  EXPECT_EQ(message.unpaired_real(), 2U);
  EXPECT_EQ(message.unpaired_virtual(), 3U);
  EXPECT_EQ(message.out_of_order(), 1U);
  EXPECT_EQ(message.skipped_busy(), 4U);
  EXPECT_EQ(message.rejected_input(), 5U);
  EXPECT_EQ(message.failed(), 6U);
}

TEST(ToSynthesisReportMsg, WithoutRoiOrFallbackLeavesThemZero) {
  SynthesisReport report;
  report.transform_source = TransformSource::kEstimated;
  const svr_msgs::msg::SynthesisReport message = ToSynthesisReportMsg(report, Header(), 0.0, SynthesisRunStats());
  EXPECT_FALSE(message.fallback_used());
  EXPECT_EQ(message.rejection(), "accepted");
  EXPECT_EQ(message.roi_width(), 0.0F);
  EXPECT_TRUE(message.object_warps().empty());
  EXPECT_DOUBLE_EQ(message.H_real_virtual()[0], 1.0);  // identity by default
  EXPECT_DOUBLE_EQ(message.H_real_virtual()[1], 0.0);
}

}  // namespace
}  // namespace svr::synthesis
