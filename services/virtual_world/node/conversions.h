#pragma once

// Messages <-> the virtual world core's types, for the node. Geometry, images, clouds and
// camera info go through common/msgs (svr/msgs/*.h); these are the service's own.
//
// Frames: V the virtual world frame, P the physical world frame (the sim's ground truth), B
// the base. nav_msgs/Odometry carries its twist in the child frame B; PoseSample and
// PhysicalPoseSample carry theirs in V and P (pose_sample.h), so the twist is rotated by
// R_virtual_base (R_physical_base) on the way in and back on the way out.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geometry_msgs/msg/PoseStamped.h"
#include "nav_msgs/msg/Odometry.h"
#include "std_msgs/msg/Header.h"
#include "svr/scenario/episode_monitor.h"
#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/virtual_world/pose_sample.h"
#include "svr/virtual_world/virtual_world.h"
#include "svr_msgs/msg/CollisionEvent.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/ScenarioState.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::virtual_world {

/// The ego's virtual pose from colocation's odometry (pose of B in V, twist in B).
/// @throws ConversionError for an orientation that is not a unit quaternion (svr/msgs/geometry.h).
PoseSample PoseSampleFromOdometry(const nav_msgs::msg::Odometry& odom);

/// A ground-truth sample from the sim's odometry (pose of B in P, twist in B).
/// @throws ConversionError for an orientation that is not a unit quaternion (svr/msgs/geometry.h).
PhysicalPoseSample PhysicalPoseSampleFromOdometry(const nav_msgs::msg::Odometry& odom);

/// @p pose as odometry of @p child_frame in @p header's frame, twist in the child frame;
/// covariances zero.
nav_msgs::msg::Odometry ToOdometryMsg(const PoseSample& pose, const std_msgs::msg::Header& header,
                                      const std::string& child_frame);

/// X_frame_child as a PoseStamped in @p header's frame.
geometry_msgs::msg::PoseStamped ToPoseStampedMsg(const Eigen::Isometry3d& X_frame_child,
                                                 const std_msgs::msg::Header& header);

/// Every agent, in order.
svr_msgs::msg::ObstacleArray ToObstacleArrayMsg(const std::vector<Obstacle>& obstacles,
                                                const std_msgs::msg::Header& header);

/// Every light, in order; the time to change narrowed to float (+inf stays +inf).
svr_msgs::msg::TrafficLightArray ToTrafficLightArrayMsg(const std::vector<TrafficLightStatus>& lights,
                                                        const std_msgs::msg::Header& header);

/// An ego contact: first "ego", the contact point on the ground (z = 0).
svr_msgs::msg::CollisionEvent ToCollisionEventMsg(const CollisionEvent& contact, const std_msgs::msg::Header& header);

/// The scenario's state: its phase and fired events from @p status, the counts so far from
/// @p current, and the outcome from @p final_outcome (pending while it is nullopt).
svr_msgs::msg::ScenarioState ToScenarioStateMsg(const std::string& scenario, const std::string& world,
                                                const ScenarioStatus& status,
                                                const scenario::EpisodeOutcome& current,
                                                const std::optional<scenario::EpisodeOutcome>& final_outcome,
                                                const std_msgs::msg::Header& header);

}  // namespace svr::virtual_world
