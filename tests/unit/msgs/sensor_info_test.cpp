#include "svr/msgs/sensor_info.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"

namespace svr::msgs {
namespace {

geometry::CameraIntrinsics Intrinsics(int width, int height, double fx, double fy, double cx, double cy) {
  geometry::CameraIntrinsics in;
  in.width = width;
  in.height = height;
  in.fx = fx;
  in.fy = fy;
  in.cx = cx;
  in.cy = cy;
  return in;
}

TEST(CameraInfo, RoundTripsPinholeIntrinsicsAndFillsAMonocularProjection) {
  const geometry::CameraIntrinsics in = Intrinsics(320, 240, 277.1, 276.9, 159.5, 119.5);
  std_msgs::msg::Header header;
  header.frame_id("camera_optical");
  const sensor_msgs::msg::CameraInfo info = ToCameraInfoMsg(in, header);
  EXPECT_EQ(info.width(), 320U);
  EXPECT_EQ(info.header().frame_id(), "camera_optical");
  EXPECT_DOUBLE_EQ(info.p()[0], 277.1);
  EXPECT_DOUBLE_EQ(info.p()[6], 119.5);
  EXPECT_DOUBLE_EQ(info.k()[8], 1.0);
  const geometry::CameraIntrinsics back = FromCameraInfo(info);
  EXPECT_EQ(back.height, 240);
  EXPECT_DOUBLE_EQ(back.fy, 276.9);
  EXPECT_DOUBLE_EQ(back.cx, 159.5);
  EXPECT_TRUE(back.undistorted());
}

TEST(CameraInfo, CarriesPlumbBobDistortionBothWays) {
  geometry::CameraIntrinsics in = Intrinsics(320, 240, 277.1, 276.9, 159.5, 119.5);
  in.k1 = -0.12;
  in.k2 = 0.03;
  in.p1 = 0.001;
  in.p2 = -0.002;
  in.k3 = 0.0004;
  const sensor_msgs::msg::CameraInfo info = ToCameraInfoMsg(in, {});
  EXPECT_EQ(info.distortion_model(), "plumb_bob");
  ASSERT_EQ(info.d().size(), 5U);
  EXPECT_DOUBLE_EQ(info.d()[0], -0.12);
  EXPECT_DOUBLE_EQ(info.d()[4], 0.0004);
  const geometry::CameraIntrinsics back = FromCameraInfo(info);
  EXPECT_DOUBLE_EQ(back.k2, 0.03);
  EXPECT_DOUBLE_EQ(back.p1, 0.001);
  EXPECT_DOUBLE_EQ(back.p2, -0.002);
}

TEST(CameraInfo, RefusesADistortionItCannotRepresent) {
  sensor_msgs::msg::CameraInfo info = ToCameraInfoMsg(Intrinsics(320, 240, 277.1, 276.9, 159.5, 119.5), {});
  info.distortion_model("rational_polynomial");
  info.d({0.1, 0, 0, 0, 0, 0, 0, 0});
  try {
    FromCameraInfo(info);
    FAIL() << "a rational_polynomial distortion was taken";
  } catch (const ConversionError& error) {
    EXPECT_NE(std::string(error.what()).find("rational_polynomial"), std::string::npos) << error.what();
  }
  info.d({0, 0, 0, 0, 0, 0, 0, 0});  // all zero: nothing lost
  EXPECT_TRUE(FromCameraInfo(info).undistorted());
  geometry::CameraIntrinsics nan_distortion = Intrinsics(320, 240, 277.1, 276.9, 159.5, 119.5);
  nan_distortion.k1 = std::nan("");
  EXPECT_THROW(ToCameraInfoMsg(nan_distortion, {}), ConversionError);
}

TEST(CameraInfo, RejectsEmptyOrDegenerateCameras) {
  EXPECT_THROW(ToCameraInfoMsg(Intrinsics(0, 240, 1, 1, 0, 0), {}), ConversionError);
  EXPECT_THROW(ToCameraInfoMsg(Intrinsics(320, 240, -1, 1, 0, 0), {}), ConversionError);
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
