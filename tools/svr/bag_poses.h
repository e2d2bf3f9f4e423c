// What the `svr bag` analyses (plot-trajectory, synthesis-deviation) share when they read a
// recorded run: type checks of the topics they decode and stamped pose series.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "nav_msgs/msg/Odometry.h"
#include "svr/recorder/bag_reader.h"

namespace svr::cli {

struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
};

/// @throws std::runtime_error if the bag records one of @p expected's topics (name -> ROS
/// type) under another type.
void CheckTopicTypes(const recorder::BagInfo& info, const std::map<std::string, std::string>& expected);

/// Appends @p odom's pose unless its stamp is not after the last one (the gateway repeats its
/// start pose while it holds the start: the first is kept).
/// @throws msgs::ConversionError for an invalid quaternion.
void AppendPose(std::vector<StampedPose>& poses, const nav_msgs::msg::Odometry& odom);

/// The pose at @p t_ns interpolated (translation linearly, rotation by slerp) between the two
/// samples around it, each at most @p max_gap_ns away; nullopt outside the series or in a
/// longer gap. @p poses must be in increasing stamp order.
std::optional<Eigen::Isometry3d> InterpolatePose(const std::vector<StampedPose>& poses, std::int64_t t_ns,
                                                 std::int64_t max_gap_ns);

}  // namespace svr::cli
