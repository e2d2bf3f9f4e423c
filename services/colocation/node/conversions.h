#pragma once

// Messages <-> the colocation core's types, for the colocation node. Time, headers, geometry,
// clouds and odometry go through common/msgs (svr/msgs/*.h); what is here is the service's
// own choice of fields: the IMU reading, the static map's points, the two odometry outputs,
// the transforms and the status message.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geometry_msgs/msg/TransformStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/colocation/colocation.h"
#include "svr/colocation/vr_matching.h"
#include "svr_msgs/msg/ColocationStatus.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace svr::colocation {

/// The reading of @p imu: its stamp, linear_acceleration (the specific force) and
/// angular_velocity, in the IMU frame; the orientation estimate is not read.
/// @throws svr::msgs::ConversionError for a stamp that is not a time (msgs::ToNanoseconds).
ImuReading ToImuReading(const sensor_msgs::msg::Imu& imu);

/// The forward speed of a wheel odometry message: twist.linear.x, m/s along base x.
double ForwardSpeedOf(const nav_msgs::msg::Odometry& odom);

/// The positions of the virtual world's static map, p_virtual_point in V as doubles (points
/// with a non-finite coordinate are skipped).
/// @throws svr::msgs::ConversionError as msgs::PositionsFromPointCloud2.
std::vector<Eigen::Vector3d> StaticMapPointsFromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud);

/// ColocationStatus_Constants::STATE_* of @p status.
std::uint8_t ToStateCode(FilterStatus status);

/// /svr/coloc/real_odom: X_odom_base of @p pose in frame odom, its velocity and rate in base.
/// @throws svr::msgs::ConversionError as msgs::ToOdometryMsg.
nav_msgs::msg::Odometry ToRealOdometryMsg(const PoseOutput& pose);

/// /svr/coloc/virtual_odom: X_virtual_base of @p pose in frame virtual_world, its velocity and
/// rate in base. @throws svr::msgs::ConversionError as msgs::ToOdometryMsg.
nav_msgs::msg::Odometry ToVirtualOdometryMsg(const PoseOutput& pose);

/// X_parent_child as a TransformStamped at @p stamp_ns.
/// @throws svr::msgs::ConversionError as msgs::MakeHeader and msgs::ToTransformMsg.
geometry_msgs::msg::TransformStamped ToTransformStampedMsg(std::int64_t stamp_ns, const std::string& parent,
                                                           const std::string& child,
                                                           const Eigen::Isometry3d& X_parent_child);

/// The /tf message of a scan update at @p stamp_ns: virtual_world <- odom (@p X_virtual_odom),
/// then odom <- base (@p X_odom_base). @throws svr::msgs::ConversionError as ToTransformStampedMsg.
tf2_msgs::msg::TFMessage ToTfMsg(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_odom,
                                 const Eigen::Isometry3d& X_odom_base);

/// The status of one scan: @p report under @p method, the transform and its covariance of
/// @p filter (sigma xy the larger of the x and y standard deviations), the dropped inputs
/// of @p counters, and the VR matching fields of @p last_vr_matching when there is one
/// (left zero otherwise). @throws svr::msgs::ConversionError as msgs::MakeHeader.
svr_msgs::msg::ColocationStatus ToColocationStatusMsg(const ScanReport& report, const std::string& method,
                                                      const ColocationCounters& counters, const LisFilter& filter,
                                                      const std::optional<VrMatchingError>& last_vr_matching);

}  // namespace svr::colocation
