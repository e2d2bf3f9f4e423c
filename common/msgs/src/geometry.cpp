#include "svr/msgs/geometry.h"

#include <cmath>
#include <sstream>
#include <string>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

std::string Describe(double x, double y, double z, double w) {
  std::ostringstream out;
  out.precision(17);
  out << "(x " << x << ", y " << y << ", z " << z << ", w " << w << ")";
  return out.str();
}

}  // namespace

Eigen::Vector3d ToEigen(const geometry_msgs::msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d ToEigen(const geometry_msgs::msg::Point& p) { return {p.x(), p.y(), p.z()}; }

Eigen::Quaterniond ToEigen(const geometry_msgs::msg::Quaternion& q) {
  const Eigen::Quaterniond q_eigen(q.w(), q.x(), q.y(), q.z());  // Eigen's constructor is w first
  if (!q_eigen.coeffs().allFinite()) {
    throw ConversionError("Quaternion: non-finite component in " +
                          Describe(q.x(), q.y(), q.z(), q.w()));
  }
  const double norm = q_eigen.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    std::ostringstream out;
    out << "Quaternion: norm " << norm << " of " << Describe(q.x(), q.y(), q.z(), q.w())
        << " is not within " << kQuaternionNormTolerance << " of 1";
    throw ConversionError(out.str());
  }
  return q_eigen.normalized();
}

Eigen::Isometry3d ToEigen(const geometry_msgs::msg::Pose& pose) {
  Eigen::Isometry3d X_parent_child = Eigen::Isometry3d::Identity();
  X_parent_child.linear() = ToEigen(pose.orientation()).toRotationMatrix();
  X_parent_child.translation() = ToEigen(pose.position());
  return X_parent_child;
}

Eigen::Isometry3d ToEigen(const geometry_msgs::msg::Transform& transform) {
  Eigen::Isometry3d X_parent_child = Eigen::Isometry3d::Identity();
  X_parent_child.linear() = ToEigen(transform.rotation()).toRotationMatrix();
  X_parent_child.translation() = ToEigen(transform.translation());
  return X_parent_child;
}

geometry_msgs::msg::Vector3 ToVector3Msg(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Vector3 msg;
  msg.x(v.x());
  msg.y(v.y());
  msg.z(v.z());
  return msg;
}

geometry_msgs::msg::Point ToPointMsg(const Eigen::Vector3d& p) {
  geometry_msgs::msg::Point msg;
  msg.x(p.x());
  msg.y(p.y());
  msg.z(p.z());
  return msg;
}

geometry_msgs::msg::Quaternion ToQuaternionMsg(const Eigen::Quaterniond& q) {
  const double norm = q.norm();
  if (!q.coeffs().allFinite() || norm == 0.0) {
    throw ConversionError("Quaternion: cannot normalize " + Describe(q.x(), q.y(), q.z(), q.w()));
  }
  const Eigen::Quaterniond unit = q.normalized();
  geometry_msgs::msg::Quaternion msg;
  msg.x(unit.x());
  msg.y(unit.y());
  msg.z(unit.z());
  msg.w(unit.w());
  return msg;
}

geometry_msgs::msg::Pose ToPoseMsg(const Eigen::Isometry3d& X_parent_child) {
  geometry_msgs::msg::Pose msg;
  msg.position(ToPointMsg(X_parent_child.translation()));
  msg.orientation(ToQuaternionMsg(Eigen::Quaterniond(X_parent_child.linear())));
  return msg;
}

geometry_msgs::msg::Transform ToTransformMsg(const Eigen::Isometry3d& X_parent_child) {
  geometry_msgs::msg::Transform msg;
  msg.translation(ToVector3Msg(X_parent_child.translation()));
  msg.rotation(ToQuaternionMsg(Eigen::Quaterniond(X_parent_child.linear())));
  return msg;
}

}  // namespace svr::msgs
