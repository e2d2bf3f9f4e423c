#include "conversions.h"

#include <algorithm>
#include <cmath>

#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"

namespace svr::colocation {

namespace frames = dds::frames;
using msgs::MakeHeader;

ImuReading ToImuReading(const sensor_msgs::msg::Imu& imu) {
  ImuReading reading;
  reading.t_ns = msgs::ToNanoseconds(imu.header().stamp());
  reading.accel = msgs::ToEigen(imu.linear_acceleration());
  reading.gyro = msgs::ToEigen(imu.angular_velocity());
  return reading;
}

double ForwardSpeedOf(const nav_msgs::msg::Odometry& odom) { return odom.twist().twist().linear().x(); }

std::vector<Eigen::Vector3d> StaticMapPointsFromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& p : msgs::PositionsFromPointCloud2(cloud)) points.push_back(p.cast<double>());
  return points;
}

std::uint8_t ToStateCode(FilterStatus status) {
  switch (status) {
    case FilterStatus::kInitialising:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_INITIALISING;
    case FilterStatus::kTracking:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_TRACKING;
    case FilterStatus::kLioOnly:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_LIO_ONLY;
    case FilterStatus::kLost:
      return svr_msgs::msg::ColocationStatus_Constants::STATE_LOST;
  }
  return svr_msgs::msg::ColocationStatus_Constants::STATE_LOST;
}

nav_msgs::msg::Odometry ToRealOdometryMsg(const PoseOutput& pose) {
  const Eigen::Matrix3d R_odom_base = pose.X_odom_base.linear();
  return msgs::ToOdometryMsg(MakeHeader(pose.t_ns, frames::kOdom), frames::kBase, pose.X_odom_base,
                             R_odom_base.transpose() * pose.v_odom, pose.omega_base);
}

nav_msgs::msg::Odometry ToVirtualOdometryMsg(const PoseOutput& pose) {
  const Eigen::Matrix3d R_virtual_base = pose.X_virtual_base.linear();
  return msgs::ToOdometryMsg(MakeHeader(pose.t_ns, frames::kVirtualWorld), frames::kBase, pose.X_virtual_base,
                             R_virtual_base.transpose() * pose.v_virtual, pose.omega_base);
}

geometry_msgs::msg::TransformStamped ToTransformStampedMsg(std::int64_t stamp_ns, const std::string& parent,
                                                           const std::string& child,
                                                           const Eigen::Isometry3d& X_parent_child) {
  geometry_msgs::msg::TransformStamped transform;
  transform.header(MakeHeader(stamp_ns, parent));
  transform.child_frame_id(child);
  transform.transform(msgs::ToTransformMsg(X_parent_child));
  return transform;
}

tf2_msgs::msg::TFMessage ToTfMsg(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_odom,
                                 const Eigen::Isometry3d& X_odom_base) {
  tf2_msgs::msg::TFMessage transforms;
  transforms.transforms().push_back(ToTransformStampedMsg(stamp_ns, frames::kVirtualWorld, frames::kOdom, X_virtual_odom));
  transforms.transforms().push_back(ToTransformStampedMsg(stamp_ns, frames::kOdom, frames::kBase, X_odom_base));
  return transforms;
}

svr_msgs::msg::ColocationStatus ToColocationStatusMsg(const ScanReport& report, const std::string& method,
                                                      const ColocationCounters& counters, const LisFilter& filter,
                                                      const std::optional<VrMatchingError>& last_vr_matching) {
  svr_msgs::msg::ColocationStatus message;
  message.header(MakeHeader(report.stamp_ns, frames::kVirtualWorld));
  message.state(ToStateCode(report.status));
  message.method(method);
  message.updated(report.update.updated);
  message.skipped(report.skipped);
  message.effective_points(static_cast<std::uint32_t>(report.update.real_effective_points));
  message.virtual_effective_points(static_cast<std::uint32_t>(report.update.virtual_effective_points));
  message.iterations(static_cast<std::uint32_t>(report.update.iterations));
  message.converged(report.update.converged);
  message.degenerate(report.update.degenerate);
  message.latency_ms(static_cast<float>(report.wall_ms));
  if (last_vr_matching) {
    message.vr_matching_error_m(static_cast<float>(last_vr_matching->mean_m));
    message.vr_matching_p95_m(static_cast<float>(last_vr_matching->p95_m));
    message.vr_matched_points(static_cast<std::uint32_t>(last_vr_matching->associated));
  }
  message.virtual_from_real(msgs::ToTransformMsg(filter.X_virtual_odom()));
  const Matrix6d& S = filter.transform_covariance();
  message.transform_sigma_xy_m(static_cast<float>(std::sqrt(std::max(S(0, 0), S(1, 1)))));
  message.transform_sigma_yaw_rad(static_cast<float>(std::sqrt(S(5, 5))));
  message.dropped_imu(counters.imu_out_of_order + counters.imu_non_finite);
  message.dropped_scans(counters.scans_out_of_order + counters.scans_without_imu + counters.scans_no_effective_points);
  message.dropped_points(counters.points_non_finite + counters.points_blind + counters.points_far);
  message.reinitialisations(counters.reinitialisations);
  return message;
}

}  // namespace svr::colocation
