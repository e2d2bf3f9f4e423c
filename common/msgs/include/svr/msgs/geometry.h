#pragma once

#include <Eigen/Geometry>

#include "geometry_msgs/msg/Point.h"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/Quaternion.h"
#include "geometry_msgs/msg/Transform.h"
#include "geometry_msgs/msg/Vector3.h"

namespace svr::msgs {

/// Largest accepted | |q| - 1 | of an incoming quaternion; within it, q is normalized.
/// A quaternion printed with 4 decimals (YAML calibration, launch files) is off by up
/// to ~2e-4 and float32 round-off by ~1e-7; beyond 1e-3 the message is wrong, not
/// rounded (e.g. a default-constructed geometry_msgs Quaternion, all zeros).
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// Translations and points are copied as they are; they are not checked for finiteness.
Eigen::Vector3d ToEigen(const geometry_msgs::msg::Vector3& v);
Eigen::Vector3d ToEigen(const geometry_msgs::msg::Point& p);

/// The unit quaternion of `q` (normalized).
/// @throws ConversionError if a component is non-finite or | |q| - 1 | > kQuaternionNormTolerance.
Eigen::Quaterniond ToEigen(const geometry_msgs::msg::Quaternion& q);

/// X_parent_child from a Pose of child in parent (position p_parent_child, orientation R_parent_child).
/// @throws ConversionError for the orientation, as ToEigen(Quaternion).
Eigen::Isometry3d ToEigen(const geometry_msgs::msg::Pose& pose);

/// X_parent_child from a Transform (translation p_parent_child, rotation R_parent_child).
/// @throws ConversionError for the rotation, as ToEigen(Quaternion).
Eigen::Isometry3d ToEigen(const geometry_msgs::msg::Transform& transform);

geometry_msgs::msg::Vector3 ToVector3Msg(const Eigen::Vector3d& v);
geometry_msgs::msg::Point ToPointMsg(const Eigen::Vector3d& p);

/// `q` normalized (Eigen quaternions built from rotation matrices drift slightly from unit norm).
/// @throws ConversionError if a component is non-finite or q has zero norm.
geometry_msgs::msg::Quaternion ToQuaternionMsg(const Eigen::Quaterniond& q);

/// The Pose of X_parent_child: its translation and the quaternion of its linear part.
/// Precondition (not checked): X_parent_child.linear() is a rotation matrix.
/// @throws ConversionError as ToQuaternionMsg.
geometry_msgs::msg::Pose ToPoseMsg(const Eigen::Isometry3d& X_parent_child);

/// The Transform of X_parent_child, with the precondition and throws of ToPoseMsg.
geometry_msgs::msg::Transform ToTransformMsg(const Eigen::Isometry3d& X_parent_child);

}  // namespace svr::msgs
