// The colocation node's message conversions: the IMU reading, the static map's points, the
// real and virtual odometry (velocity into the base frame), the transforms and the status.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "conversions.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"

namespace svr::colocation {
namespace {

Eigen::Isometry3d YawedAt(double yaw, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = p;
  return X;
}

TEST(ColocationConversions, ImuReadingIsTheStampSpecificForceAndRate) {
  sensor_msgs::msg::Imu imu;
  imu.header(msgs::MakeHeader(1'234'567'890, "imu_link"));
  imu.linear_acceleration(msgs::ToVector3Msg(Eigen::Vector3d(0.1, 0.2, 9.8)));
  imu.angular_velocity(msgs::ToVector3Msg(Eigen::Vector3d(0.01, -0.02, 0.3)));
  const ImuReading reading = ToImuReading(imu);
  EXPECT_EQ(reading.t_ns, 1'234'567'890);
  EXPECT_TRUE(reading.accel.isApprox(Eigen::Vector3d(0.1, 0.2, 9.8)));
  EXPECT_TRUE(reading.gyro.isApprox(Eigen::Vector3d(0.01, -0.02, 0.3)));
}

TEST(ColocationConversions, WheelSpeedIsTheTwistsForwardComponent) {
  nav_msgs::msg::Odometry odom;
  odom.twist().twist().linear().x(0.37);
  odom.twist().twist().linear().y(5.0);
  EXPECT_DOUBLE_EQ(ForwardSpeedOf(odom), 0.37);
}

TEST(ColocationConversions, StaticMapPointsAreThePositionsAsDoublesWithoutNonFiniteOnes) {
  const std::vector<Eigen::Vector3f> positions = {Eigen::Vector3f(1, 2, 3),
                                                  Eigen::Vector3f(NAN, 0, 0), Eigen::Vector3f(-4, 5.5F, 0)};
  const std::vector<Eigen::Vector3d> points =
      StaticMapPointsFromPointCloud2(msgs::PositionsToPointCloud2(positions, msgs::MakeHeader(0, "virtual_world")));
  ASSERT_EQ(points.size(), 2U);
  EXPECT_TRUE(points[0].isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(points[1].isApprox(Eigen::Vector3d(-4, 5.5, 0)));
}

TEST(ColocationConversions, StateCodesFollowTheFilterStatus) {
  namespace codes = svr_msgs::msg::ColocationStatus_Constants;
  EXPECT_EQ(ToStateCode(FilterStatus::kInitialising), codes::STATE_INITIALISING);
  EXPECT_EQ(ToStateCode(FilterStatus::kTracking), codes::STATE_TRACKING);
  EXPECT_EQ(ToStateCode(FilterStatus::kLioOnly), codes::STATE_LIO_ONLY);
  EXPECT_EQ(ToStateCode(FilterStatus::kLost), codes::STATE_LOST);
}

TEST(ColocationConversions, OdometryTwistsAreInTheBaseFrame) {
  PoseOutput pose;
  pose.t_ns = 5'000'000'000;
  pose.X_odom_base = YawedAt(M_PI / 2, Eigen::Vector3d(1, 2, 0));
  pose.X_virtual_base = YawedAt(M_PI, Eigen::Vector3d(10, 20, 0));
  pose.v_odom = Eigen::Vector3d(0, 0.5, 0);      // base heading +y in O: 0.5 m/s forward
  pose.v_virtual = Eigen::Vector3d(-0.5, 0, 0);  // base heading -x in V: the same forward
  pose.omega_base = Eigen::Vector3d(0, 0, 0.1);
  const nav_msgs::msg::Odometry real = ToRealOdometryMsg(pose);
  EXPECT_EQ(real.header().frame_id(), "odom");
  EXPECT_EQ(real.child_frame_id(), "base_link");
  EXPECT_EQ(msgs::ToNanoseconds(real.header().stamp()), 5'000'000'000);
  EXPECT_TRUE(msgs::ToEigen(real.pose().pose()).isApprox(pose.X_odom_base, 1e-12));
  EXPECT_TRUE(msgs::ToEigen(real.twist().twist().linear()).isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-12));
  EXPECT_DOUBLE_EQ(real.twist().twist().angular().z(), 0.1);
  const nav_msgs::msg::Odometry virtual_odom = ToVirtualOdometryMsg(pose);
  EXPECT_EQ(virtual_odom.header().frame_id(), "virtual_world");
  EXPECT_TRUE(msgs::ToEigen(virtual_odom.pose().pose()).isApprox(pose.X_virtual_base, 1e-12));
  EXPECT_TRUE(msgs::ToEigen(virtual_odom.twist().twist().linear()).isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-12));
}

TEST(ColocationConversions, TfCarriesVirtualFromOdomThenOdomFromBase) {
  const Eigen::Isometry3d X_virtual_odom = YawedAt(0.2, Eigen::Vector3d(3, 4, 0));
  const Eigen::Isometry3d X_odom_base = YawedAt(-0.1, Eigen::Vector3d(1, 0, 0));
  const tf2_msgs::msg::TFMessage tf = ToTfMsg(7'000'000'000, X_virtual_odom, X_odom_base);
  ASSERT_EQ(tf.transforms().size(), 2U);
  EXPECT_EQ(tf.transforms()[0].header().frame_id(), "virtual_world");
  EXPECT_EQ(tf.transforms()[0].child_frame_id(), "odom");
  EXPECT_TRUE(msgs::ToEigen(tf.transforms()[0].transform()).isApprox(X_virtual_odom, 1e-12));
  EXPECT_EQ(tf.transforms()[1].header().frame_id(), "odom");
  EXPECT_EQ(tf.transforms()[1].child_frame_id(), "base_link");
  EXPECT_TRUE(msgs::ToEigen(tf.transforms()[1].transform()).isApprox(X_odom_base, 1e-12));
  EXPECT_EQ(msgs::ToNanoseconds(tf.transforms()[1].header().stamp()), 7'000'000'000);
}

TEST(ColocationConversions, StatusCarriesTheReportTransformSigmasDropsAndVrMatching) {
  ScanReport report;
  report.stamp_ns = 9'000'000'000;
  report.status = FilterStatus::kTracking;
  report.update.updated = true;
  report.update.real_effective_points = 300;
  report.update.virtual_effective_points = 120;
  report.update.iterations = 4;
  report.update.converged = true;
  report.wall_ms = 12.5;
  ColocationCounters counters;
  counters.imu_out_of_order = 1;
  counters.imu_non_finite = 2;
  counters.scans_out_of_order = 3;
  counters.scans_without_imu = 4;
  counters.scans_no_effective_points = 5;
  counters.scans_rate_limited = 100;  // not a drop: a choice
  counters.points_non_finite = 6;
  counters.points_blind = 7;
  counters.points_far = 8;
  counters.reinitialisations = 9;
  LisFilter filter(LisFilterConfig{}, ImuNoiseDensities{});
  Matrix6d S = Matrix6d::Identity() * 1e-4;
  S(0, 0) = 0.04;  // sigma x 0.2 m
  S(1, 1) = 0.09;  // sigma y 0.3 m: the larger one is reported
  S(5, 5) = 0.0025;  // sigma yaw 0.05 rad
  const Eigen::Isometry3d X_virtual_odom = YawedAt(0.3, Eigen::Vector3d(1, 2, 0));
  filter.Initialize(0, NavState{}, StateMatrix::Identity(), X_virtual_odom, S);
  VrMatchingError vr;
  vr.associated = 250;
  vr.mean_m = 0.04;
  vr.p95_m = 0.09;

  const svr_msgs::msg::ColocationStatus message = ToColocationStatusMsg(report, "lis", counters, filter, vr);
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), 9'000'000'000);
  EXPECT_EQ(message.header().frame_id(), "virtual_world");
  EXPECT_EQ(message.state(), svr_msgs::msg::ColocationStatus_Constants::STATE_TRACKING);
  EXPECT_EQ(message.method(), "lis");
  EXPECT_TRUE(message.updated());
  EXPECT_EQ(message.skipped(), "");
  EXPECT_EQ(message.effective_points(), 300U);
  EXPECT_EQ(message.virtual_effective_points(), 120U);
  EXPECT_EQ(message.iterations(), 4U);
  EXPECT_TRUE(message.converged());
  EXPECT_FALSE(message.degenerate());
  EXPECT_FLOAT_EQ(message.latency_ms(), 12.5F);
  EXPECT_FLOAT_EQ(message.vr_matching_error_m(), 0.04F);
  EXPECT_FLOAT_EQ(message.vr_matching_p95_m(), 0.09F);
  EXPECT_EQ(message.vr_matched_points(), 250U);
  EXPECT_TRUE(msgs::ToEigen(message.virtual_from_real()).isApprox(X_virtual_odom, 1e-12));
  EXPECT_FLOAT_EQ(message.transform_sigma_xy_m(), 0.3F);
  EXPECT_FLOAT_EQ(message.transform_sigma_yaw_rad(), 0.05F);
  EXPECT_EQ(message.dropped_imu(), 3U);     // 1 + 2
  EXPECT_EQ(message.dropped_scans(), 12U);  // 3 + 4 + 5
  EXPECT_EQ(message.dropped_points(), 21U); // 6 + 7 + 8
  EXPECT_EQ(message.reinitialisations(), 9U);

  const svr_msgs::msg::ColocationStatus without_vr = ToColocationStatusMsg(report, "lis", counters, filter, std::nullopt);
  EXPECT_EQ(without_vr.vr_matched_points(), 0U);
  EXPECT_FLOAT_EQ(without_vr.vr_matching_error_m(), 0.0F);
}

}  // namespace
}  // namespace svr::colocation
