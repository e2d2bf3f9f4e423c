// What the `svr bag` analyses (plot-trajectory, synthesis-deviation) share when they read a
// recorded run: one pass over the topics they decode, and stamped pose series.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "nav_msgs/msg/Odometry.h"
#include "svr/bag/bag_reader.h"

namespace svr::cli {

struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
};

/// Passes every message of @p types' topics (name -> ROS type) to @p decode in the bag's
/// order. @p decode returns whether it decoded the message; one that returns false or throws
/// (msgs::ConversionError: an invalid quaternion, say) is counted and skipped.
/// @return the messages that did not decode, per topic.
/// @throws std::runtime_error if the bag cannot be read or records one of the topics under
///         another type.
std::map<std::string, std::uint64_t> ReadTopics(const std::string& bag,
                                                const std::map<std::string, std::string>& types,
                                                const std::function<bool(const bag::BagMessage&)>& decode);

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
