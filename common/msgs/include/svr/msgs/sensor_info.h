#pragma once

// Messages that describe a sensor or a body's motion, built from plain numbers so that the
// gateway, the virtual world and colocation fill them the same way.

#include <string>

#include <Eigen/Geometry>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "std_msgs/msg/Header.h"

namespace svr::msgs {

/// Pinhole intrinsics of an undistorted image, in pixels.
struct PinholeIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0;
  double fy = 0;
  double cx = 0;
  double cy = 0;
};

/// A CameraInfo for an ideal pinhole camera: distortion "plumb_bob" with zero coefficients,
/// K from the intrinsics, R identity, P = [K | 0] (monocular).
/// @throws ConversionError if width or height is not > 0 or a focal length is not > 0 and finite.
sensor_msgs::msg::CameraInfo ToCameraInfoMsg(const PinholeIntrinsics& intrinsics, const std_msgs::msg::Header& header);

/// The intrinsics of a CameraInfo's K matrix (distortion is not read).
/// @throws ConversionError if the size or focal lengths are not positive and finite.
PinholeIntrinsics FromCameraInfo(const sensor_msgs::msg::CameraInfo& info);

/// An Odometry of frame `child_frame` in header.frame_id: pose X_parent_child, twist in the
/// child frame (ROS convention, REP 105); covariances are left zero (not estimated).
/// @throws ConversionError as ToPoseMsg.
nav_msgs::msg::Odometry ToOdometryMsg(const std_msgs::msg::Header& header, const std::string& child_frame,
                                      const Eigen::Isometry3d& X_parent_child, const Eigen::Vector3d& linear_child,
                                      const Eigen::Vector3d& angular_child);

}  // namespace svr::msgs
