#include "svr/msgs/sensor_info.h"

#include <gtest/gtest.h>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"

namespace svr::msgs {
namespace {

TEST(CameraInfo, RoundTripsPinholeIntrinsicsAndFillsAMonocularProjection) {
  const PinholeIntrinsics in{320, 240, 277.1, 276.9, 159.5, 119.5};
  std_msgs::msg::Header header;
  header.frame_id("camera_optical");
  const sensor_msgs::msg::CameraInfo info = ToCameraInfoMsg(in, header);
  EXPECT_EQ(info.width(), 320U);
  EXPECT_EQ(info.header().frame_id(), "camera_optical");
  EXPECT_DOUBLE_EQ(info.p()[0], 277.1);
  EXPECT_DOUBLE_EQ(info.p()[6], 119.5);
  EXPECT_DOUBLE_EQ(info.k()[8], 1.0);
  const PinholeIntrinsics back = FromCameraInfo(info);
  EXPECT_EQ(back.height, 240);
  EXPECT_DOUBLE_EQ(back.fy, 276.9);
  EXPECT_DOUBLE_EQ(back.cx, 159.5);
}

TEST(CameraInfo, RejectsEmptyOrDegenerateCameras) {
  EXPECT_THROW(ToCameraInfoMsg({0, 240, 1, 1, 0, 0}, {}), ConversionError);
  EXPECT_THROW(ToCameraInfoMsg({320, 240, -1, 1, 0, 0}, {}), ConversionError);
  sensor_msgs::msg::CameraInfo zeros;  // a default message: all zeros
  EXPECT_THROW(FromCameraInfo(zeros), ConversionError);
}

TEST(Odometry, CarriesPoseInParentAndTwistInChild) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(1, 2, 0);
  X.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std_msgs::msg::Header header;
  header.frame_id("odom");
  const nav_msgs::msg::Odometry odom =
      ToOdometryMsg(header, "base_link", X, Eigen::Vector3d(0.4, 0, 0), Eigen::Vector3d(0, 0, 0.2));
  EXPECT_EQ(odom.child_frame_id(), "base_link");
  EXPECT_TRUE(ToEigen(odom.pose().pose()).isApprox(X, 1e-12));
  EXPECT_DOUBLE_EQ(odom.twist().twist().linear().x(), 0.4);
  EXPECT_DOUBLE_EQ(odom.twist().twist().angular().z(), 0.2);
}

}  // namespace
}  // namespace svr::msgs
