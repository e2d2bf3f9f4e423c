#pragma once

// Messages that describe a sensor or a body's motion, built from plain numbers so that the
// gateway, the virtual world and colocation fill them the same way.

#include <string>

#include <Eigen/Geometry>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "std_msgs/msg/Header.h"
#include "svr/geometry/camera_intrinsics.h"

namespace svr::msgs {

/// A CameraInfo of @p intrinsics: distortion "plumb_bob" with D = [k1, k2, p1, p2, k3], K from
/// the intrinsics, R identity, P = [K | 0] (monocular).
/// @throws ConversionError if width or height is not > 0, a focal length is not > 0 and
///   finite, or any other number is not finite.
sensor_msgs::msg::CameraInfo ToCameraInfoMsg(const geometry::CameraIntrinsics& intrinsics,
                                             const std_msgs::msg::Header& header);

/// The intrinsics of a CameraInfo: K, and D for "plumb_bob" (or an empty D, no distortion).
/// @throws ConversionError if the size or focal lengths are not positive and finite, or for
///   another distortion model with a non-zero coefficient (it cannot be represented).
geometry::CameraIntrinsics FromCameraInfo(const sensor_msgs::msg::CameraInfo& info);

/// An Odometry of frame `child_frame` in header.frame_id: pose X_parent_child, twist in the
/// child frame (ROS convention, REP 105); covariances are left zero (not estimated).
/// @throws ConversionError as ToPoseMsg.
nav_msgs::msg::Odometry ToOdometryMsg(const std_msgs::msg::Header& header, const std::string& child_frame,
                                      const Eigen::Isometry3d& X_parent_child, const Eigen::Vector3d& linear_child,
                                      const Eigen::Vector3d& angular_child);

}  // namespace svr::msgs
