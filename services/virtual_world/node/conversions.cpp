#include "conversions.h"

#include <cstdint>

#include "svr/msgs/geometry.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"

namespace svr::virtual_world {
namespace {

std::uint8_t LightStateValue(world::LightState state) {
  switch (state) {
    case world::LightState::kRed:
      return svr_msgs::msg::TrafficLight_Constants::STATE_RED;
    case world::LightState::kYellow:
      return svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW;
    case world::LightState::kGreen:
      return svr_msgs::msg::TrafficLight_Constants::STATE_GREEN;
  }
  return svr_msgs::msg::TrafficLight_Constants::STATE_RED;
}

std::uint8_t PhaseValue(ScenarioPhase phase) {
  switch (phase) {
    case ScenarioPhase::kWaitingForEgo:
      return svr_msgs::msg::ScenarioState_Constants::PHASE_WAITING_FOR_EGO;
    case ScenarioPhase::kRunning:
      return svr_msgs::msg::ScenarioState_Constants::PHASE_RUNNING;
    case ScenarioPhase::kFinished:
      return svr_msgs::msg::ScenarioState_Constants::PHASE_FINISHED;
  }
  return svr_msgs::msg::ScenarioState_Constants::PHASE_WAITING_FOR_EGO;
}

}  // namespace

PoseSample PoseSampleFromOdometry(const nav_msgs::msg::Odometry& odom) {
  PoseSample pose;
  pose.t_ns = msgs::ToNanoseconds(odom.header().stamp());
  const Eigen::Isometry3d X_virtual_base = msgs::ToEigen(odom.pose().pose());
  pose.p_virtual_base = X_virtual_base.translation();
  pose.q_virtual_base = Eigen::Quaterniond(X_virtual_base.linear());
  pose.v_virtual_base = X_virtual_base.linear() * msgs::ToEigen(odom.twist().twist().linear());
  pose.w_virtual_base = X_virtual_base.linear() * msgs::ToEigen(odom.twist().twist().angular());
  return pose;
}

PhysicalPoseSample PhysicalPoseSampleFromOdometry(const nav_msgs::msg::Odometry& odom) {
  PhysicalPoseSample sample;
  sample.t_ns = msgs::ToNanoseconds(odom.header().stamp());
  sample.X_physical_base = msgs::ToEigen(odom.pose().pose());
  const Eigen::Matrix3d R_physical_base = sample.X_physical_base.linear();
  sample.v_physical_base = R_physical_base * msgs::ToEigen(odom.twist().twist().linear());
  sample.w_physical_base = R_physical_base * msgs::ToEigen(odom.twist().twist().angular());
  return sample;
}

nav_msgs::msg::Odometry ToOdometryMsg(const PoseSample& pose, const std_msgs::msg::Header& header,
                                      const std::string& child_frame) {
  const Eigen::Matrix3d R_virtual_base = pose.q_virtual_base.toRotationMatrix();
  return msgs::ToOdometryMsg(header, child_frame, pose.X_virtual_base(), R_virtual_base.transpose() * pose.v_virtual_base,
                             R_virtual_base.transpose() * pose.w_virtual_base);
}

geometry_msgs::msg::PoseStamped ToPoseStampedMsg(const Eigen::Isometry3d& X_frame_child,
                                                 const std_msgs::msg::Header& header) {
  geometry_msgs::msg::PoseStamped pose;
  pose.header(header);
  pose.pose(msgs::ToPoseMsg(X_frame_child));
  return pose;
}

svr_msgs::msg::ObstacleArray ToObstacleArrayMsg(const std::vector<Obstacle>& obstacles,
                                                const std_msgs::msg::Header& header) {
  svr_msgs::msg::ObstacleArray array;
  array.header(header);
  for (const Obstacle& obstacle : obstacles) {
    svr_msgs::msg::Obstacle message;
    message.id(obstacle.id);
    message.instance(obstacle.instance);
    message.kind(obstacle.kind == scenario::AgentSpec::Kind::kPedestrian ? svr_msgs::msg::Obstacle_Constants::KIND_PEDESTRIAN
                                                                         : svr_msgs::msg::Obstacle_Constants::KIND_VEHICLE);
    message.pose(msgs::ToPoseMsg(obstacle.X_virtual_obstacle));
    message.size(msgs::ToVector3Msg(obstacle.size));
    message.velocity(msgs::ToVector3Msg(obstacle.velocity_virtual));
    message.distance_to_ego(obstacle.ego_distance_m);
    message.time_to_collision(obstacle.time_to_collision_s);
    array.obstacles().push_back(message);
  }
  return array;
}

svr_msgs::msg::TrafficLightArray ToTrafficLightArrayMsg(const std::vector<TrafficLightStatus>& lights,
                                                        const std_msgs::msg::Header& header) {
  svr_msgs::msg::TrafficLightArray array;
  array.header(header);
  for (const TrafficLightStatus& light : lights) {
    svr_msgs::msg::TrafficLight message;
    message.id(light.id);
    message.stop_line(light.stop_line);
    message.state(LightStateValue(light.state));
    message.time_to_change(static_cast<float>(light.time_to_change_s));
    array.lights().push_back(message);
  }
  return array;
}

svr_msgs::msg::CollisionEvent ToCollisionEventMsg(const CollisionEvent& contact, const std_msgs::msg::Header& header) {
  svr_msgs::msg::CollisionEvent message;
  message.header(header);
  message.first("ego");
  message.other(contact.other);
  message.position(msgs::ToPointMsg(Eigen::Vector3d(contact.position_virtual.x(), contact.position_virtual.y(), 0)));
  message.min_time_to_collision(contact.min_ttc_before_s);
  return message;
}

svr_msgs::msg::ScenarioState ToScenarioStateMsg(const std::string& scenario, const std::string& world,
                                                const ScenarioStatus& status,
                                                const scenario::EpisodeOutcome& current,
                                                const std::optional<scenario::EpisodeOutcome>& final_outcome,
                                                const std_msgs::msg::Header& header) {
  svr_msgs::msg::ScenarioState message;
  message.header(header);
  message.scenario(scenario);
  message.world(world);
  message.phase(PhaseValue(status.phase));
  message.scenario_time(status.time_s);
  message.duration(status.duration_s);
  for (const FiredEvent& event : status.fired_events) {
    message.fired_events().push_back(event.id);
    message.fired_times().push_back(event.time_s);
  }
  message.collisions(static_cast<std::uint32_t>(current.collisions));
  message.road_exits(static_cast<std::uint32_t>(current.road_exits));
  message.missed_turns(static_cast<std::uint32_t>(current.missed_turns));
  message.distance_driven(current.distance_m);
  message.route_progress(current.progress_m);
  message.min_time_to_collision(current.min_ttc_s);
  if (final_outcome) {
    message.outcome(final_outcome->passed ? svr_msgs::msg::ScenarioState_Constants::OUTCOME_PASSED
                                          : svr_msgs::msg::ScenarioState_Constants::OUTCOME_FAILED);
    message.message(final_outcome->reason);
  } else {
    message.outcome(svr_msgs::msg::ScenarioState_Constants::OUTCOME_PENDING);
  }
  return message;
}

}  // namespace svr::virtual_world
