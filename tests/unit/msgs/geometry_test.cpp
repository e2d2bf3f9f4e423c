#include "svr/msgs/geometry.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Round-off of a few double operations on unit-sized values.
constexpr double kTolerance = 1e-12;

geometry_msgs::msg::Quaternion MakeQuaternion(double x, double y, double z, double w) {
  geometry_msgs::msg::Quaternion q;
  q.x(x);
  q.y(y);
  q.z(z);
  q.w(w);
  return q;
}

// 90 degrees about z: (x, y, z, w) = (0, 0, sin 45°, cos 45°).
geometry_msgs::msg::Quaternion QuarterTurnAboutZ() {
  return MakeQuaternion(0, 0, std::sqrt(0.5), std::sqrt(0.5));
}

TEST(ToEigen, CopiesVector3AndPoint) {
  geometry_msgs::msg::Vector3 v;
  v.x(1.5);
  v.y(-2);
  v.z(3.25);
  geometry_msgs::msg::Point p;
  p.x(-4);
  p.y(5.5);
  p.z(6);
  EXPECT_EQ(ToEigen(v), Eigen::Vector3d(1.5, -2, 3.25));
  EXPECT_EQ(ToEigen(p), Eigen::Vector3d(-4, 5.5, 6));
}

TEST(ToEigen, MapsMessageQuaternionFieldsToEigenComponents) {
  // Eigen's constructor takes w first; the message is x, y, z, w.
  const Eigen::Quaterniond q = ToEigen(MakeQuaternion(0.5, -0.5, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(q.x(), 0.5);
  EXPECT_DOUBLE_EQ(q.y(), -0.5);
  EXPECT_DOUBLE_EQ(q.z(), 0.5);
  EXPECT_DOUBLE_EQ(q.w(), 0.5);
}

TEST(ToEigen, NormalizesSlightlyUnnormalizedQuaternion) {
  // (0, 0, 0.7072, 0.7072) has norm 1.00014, within kQuaternionNormTolerance.
  const Eigen::Quaterniond q = ToEigen(MakeQuaternion(0, 0, 0.7072, 0.7072));
  EXPECT_NEAR(q.norm(), 1.0, kTolerance);
  EXPECT_NEAR(q.z(), std::sqrt(0.5), kTolerance);
  EXPECT_NEAR(q.w(), std::sqrt(0.5), kTolerance);
}

TEST(ToEigen, RejectsQuaternionWithNormOffByMoreThanTolerance) {
  // (0, 0, 0, 1.01): norm 1.01, 1e-2 from 1.
  EXPECT_THAT([] { ToEigen(MakeQuaternion(0, 0, 0, 1.01)); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Quaternion: norm 1.01 of (x 0, y 0, z 0, w 1.01) is not within 0.001 of 1")));
}

TEST(ToEigen, RejectsDefaultConstructedQuaternion) {
  // fastddsgen initializes w to 0, unlike ROS 2's default w = 1.
  EXPECT_THAT([] { ToEigen(geometry_msgs::msg::Quaternion()); },
              ThrowsMessage<ConversionError>(HasSubstr("Quaternion: norm 0 of")));
}

TEST(ToEigen, RejectsNonFiniteQuaternion) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { ToEigen(MakeQuaternion(nan, 0, 0, 1)); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Quaternion: non-finite component in (x nan, y 0, z 0, w 1)")));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { ToEigen(MakeQuaternion(0, 0, 0, inf)); },
              ThrowsMessage<ConversionError>(HasSubstr("w inf")));
}

TEST(ToEigen, PoseMapsChildPointsIntoParent) {
  geometry_msgs::msg::Pose pose;
  pose.position().x(1);
  pose.position().y(2);
  pose.position().z(3);
  pose.orientation(QuarterTurnAboutZ());
  const Eigen::Isometry3d X_parent_child = ToEigen(pose);
  // R_parent_child * (1, 0, 0) = (0, 1, 0); plus p_parent_child (1, 2, 3) gives (1, 3, 3).
  const Eigen::Vector3d p_parent_point = X_parent_child * Eigen::Vector3d(1, 0, 0);
  EXPECT_TRUE(p_parent_point.isApprox(Eigen::Vector3d(1, 3, 3), kTolerance)) << p_parent_point;
}

TEST(ToEigen, TransformMapsChildPointsIntoParent) {
  geometry_msgs::msg::Transform transform;
  transform.translation().x(-1);
  transform.rotation(QuarterTurnAboutZ());
  const Eigen::Isometry3d X_parent_child = ToEigen(transform);
  // R * (0, 2, 0) = (-2, 0, 0); plus (-1, 0, 0) gives (-3, 0, 0).
  const Eigen::Vector3d p_parent_point = X_parent_child * Eigen::Vector3d(0, 2, 0);
  EXPECT_TRUE(p_parent_point.isApprox(Eigen::Vector3d(-3, 0, 0), kTolerance)) << p_parent_point;
}

TEST(ToEigen, PoseRejectsInvalidOrientation) {
  geometry_msgs::msg::Pose pose;  // orientation all zeros
  EXPECT_THAT([&] { ToEigen(pose); },
              ThrowsMessage<ConversionError>(HasSubstr("Quaternion: norm 0")));
}

TEST(ToPoseMsg, WritesTranslationAndUnitQuaternion) {
  Eigen::Isometry3d X_parent_child = Eigen::Isometry3d::Identity();
  X_parent_child.linear() = Eigen::AngleAxisd(EIGEN_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_parent_child.translation() = Eigen::Vector3d(1, 2, 3);
  const geometry_msgs::msg::Pose pose = ToPoseMsg(X_parent_child);
  EXPECT_DOUBLE_EQ(pose.position().x(), 1);
  EXPECT_DOUBLE_EQ(pose.position().y(), 2);
  EXPECT_DOUBLE_EQ(pose.position().z(), 3);
  EXPECT_NEAR(pose.orientation().x(), 0, kTolerance);
  EXPECT_NEAR(pose.orientation().y(), 0, kTolerance);
  EXPECT_NEAR(pose.orientation().z(), std::sqrt(0.5), kTolerance);
  EXPECT_NEAR(pose.orientation().w(), std::sqrt(0.5), kTolerance);
}

TEST(ToPoseMsg, RoundTripsThroughToEigen) {
  Eigen::Isometry3d X_world_body = Eigen::Isometry3d::Identity();
  X_world_body.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  X_world_body.translation() = Eigen::Vector3d(-7.5, 0.25, 12);
  EXPECT_TRUE(ToEigen(ToPoseMsg(X_world_body)).isApprox(X_world_body, kTolerance));
  EXPECT_TRUE(ToEigen(ToTransformMsg(X_world_body)).isApprox(X_world_body, kTolerance));
}

TEST(ToVector3Msg, RoundTripsThroughToEigen) {
  const Eigen::Vector3d v(0.1, -0.2, 1e6);
  EXPECT_EQ(ToEigen(ToVector3Msg(v)), v);
  EXPECT_EQ(ToEigen(ToPointMsg(v)), v);
}

TEST(ToQuaternionMsg, NormalizesItsInput) {
  // (0, 0, 3, 4) / 5 = (0, 0, 0.6, 0.8).
  const auto q = ToQuaternionMsg(Eigen::Quaterniond(4, 0, 0, 3));
  EXPECT_NEAR(q.z(), 0.6, kTolerance);
  EXPECT_NEAR(q.w(), 0.8, kTolerance);
}

TEST(ToQuaternionMsg, RejectsZeroQuaternion) {
  EXPECT_THAT([] { ToQuaternionMsg(Eigen::Quaterniond(0, 0, 0, 0)); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Quaternion: cannot normalize (x 0, y 0, z 0, w 0)")));
}

}  // namespace
}  // namespace svr::msgs
