#include <cmath>
#include <limits>
#include <optional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "conversions.h"
#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"

namespace svr::virtual_world {
namespace {

using ::testing::ElementsAre;

/// Doubles through quaternions and rotations: a few ulps of 1.
constexpr double kRotationTolerance = 1e-12;
constexpr std::int64_t kStampNs = 1'700'000'000'123'456'789;

/// A yaw of 90 degrees at (1, 2, 0), driving forward at 2 m/s and turning left at 0.5 rad/s.
nav_msgs::msg::Odometry TurningOdometry() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(1, 2, 0);
  return msgs::ToOdometryMsg(msgs::MakeHeader(kStampNs, "virtual_world"), "base", X, Eigen::Vector3d(2, 0, 0),
                             Eigen::Vector3d(0, 0, 0.5));
}

TEST(VirtualWorldConversions, OdometryTwistInTheBaseBecomesATwistInTheWorld) {
  const PoseSample pose = PoseSampleFromOdometry(TurningOdometry());
  EXPECT_EQ(pose.t_ns, kStampNs);
  EXPECT_TRUE(pose.p_virtual_base.isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_NEAR(pose.Yaw(), M_PI / 2, kRotationTolerance);
  // Forward in B at yaw 90 degrees is +y in V.
  EXPECT_NEAR(pose.v_virtual_base.x(), 0, kRotationTolerance);
  EXPECT_NEAR(pose.v_virtual_base.y(), 2, kRotationTolerance);
  EXPECT_NEAR(pose.w_virtual_base.z(), 0.5, kRotationTolerance);

  const PhysicalPoseSample sample = PhysicalPoseSampleFromOdometry(TurningOdometry());
  EXPECT_EQ(sample.t_ns, kStampNs);
  EXPECT_TRUE(sample.X_physical_base.isApprox(pose.X_virtual_base()));
  EXPECT_TRUE(sample.v_physical_base.isApprox(pose.v_virtual_base));
  EXPECT_TRUE(sample.w_physical_base.isApprox(pose.w_virtual_base));
}

TEST(VirtualWorldConversions, APoseSampleGoesBackToTheSameOdometry) {
  const nav_msgs::msg::Odometry in = TurningOdometry();
  const nav_msgs::msg::Odometry out =
      ToOdometryMsg(PoseSampleFromOdometry(in), msgs::MakeHeader(kStampNs, "virtual_world"), "base");
  EXPECT_EQ(msgs::ToNanoseconds(out.header().stamp()), kStampNs);
  EXPECT_EQ(out.header().frame_id(), "virtual_world");
  EXPECT_EQ(out.child_frame_id(), "base");
  EXPECT_TRUE(msgs::ToEigen(out.pose().pose()).isApprox(msgs::ToEigen(in.pose().pose())));
  EXPECT_NEAR(out.twist().twist().linear().x(), 2, kRotationTolerance);
  EXPECT_NEAR(out.twist().twist().linear().y(), 0, kRotationTolerance);
  EXPECT_NEAR(out.twist().twist().angular().z(), 0.5, kRotationTolerance);
}

TEST(VirtualWorldConversions, AZeroOrientationIsAConversionError) {
  nav_msgs::msg::Odometry odom = TurningOdometry();
  odom.pose().pose().orientation(geometry_msgs::msg::Quaternion{});
  odom.pose().pose().orientation().w(0);
  EXPECT_THROW(PoseSampleFromOdometry(odom), msgs::ConversionError);
  EXPECT_THROW(PhysicalPoseSampleFromOdometry(odom), msgs::ConversionError);
}

TEST(VirtualWorldConversions, PoseStampedKeepsHeaderAndPose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(3, -1, 0.5);
  const geometry_msgs::msg::PoseStamped pose = ToPoseStampedMsg(X, msgs::MakeHeader(kStampNs, "virtual_world"));
  EXPECT_EQ(msgs::ToNanoseconds(pose.header().stamp()), kStampNs);
  EXPECT_EQ(pose.header().frame_id(), "virtual_world");
  EXPECT_TRUE(msgs::ToEigen(pose.pose()).isApprox(X));
}

TEST(VirtualWorldConversions, ObstaclesCarryIdInstanceKindAndMotion) {
  Obstacle walker;
  walker.id = "walker";
  walker.instance = 42;
  walker.kind = scenario::AgentSpec::Kind::kPedestrian;
  walker.X_virtual_obstacle.translation() = Eigen::Vector3d(4, 5, 0.9);
  walker.size = Eigen::Vector3d(0.3, 0.3, 1.8);
  walker.velocity_virtual = Eigen::Vector3d(0, 1.2, 0);
  walker.ego_distance_m = 3.5;
  Obstacle car;
  car.id = "car";
  const svr_msgs::msg::ObstacleArray array = ToObstacleArrayMsg({walker, car}, msgs::MakeHeader(kStampNs, "virtual_world"));
  EXPECT_EQ(msgs::ToNanoseconds(array.header().stamp()), kStampNs);
  ASSERT_EQ(array.obstacles().size(), 2U);
  const svr_msgs::msg::Obstacle& first = array.obstacles()[0];
  EXPECT_EQ(first.id(), "walker");
  EXPECT_EQ(first.instance(), 42);
  EXPECT_EQ(first.kind(), svr_msgs::msg::Obstacle_Constants::KIND_PEDESTRIAN);
  EXPECT_DOUBLE_EQ(first.pose().position().z(), 0.9);
  EXPECT_DOUBLE_EQ(first.size().z(), 1.8);
  EXPECT_DOUBLE_EQ(first.velocity().y(), 1.2);
  EXPECT_DOUBLE_EQ(first.distance_to_ego(), 3.5);
  EXPECT_TRUE(std::isinf(first.time_to_collision()));
  EXPECT_EQ(array.obstacles()[1].kind(), svr_msgs::msg::Obstacle_Constants::KIND_VEHICLE);
}

TEST(VirtualWorldConversions, LightsMapTheirStateAndNarrowTheTimeToChange) {
  TrafficLightStatus red;
  red.id = "light_w_eb";
  red.stop_line = "stop_w_eb";
  red.state = world::LightState::kRed;
  red.time_to_change_s = 1.25;
  TrafficLightStatus yellow = red;
  yellow.state = world::LightState::kYellow;
  TrafficLightStatus green = red;
  green.state = world::LightState::kGreen;
  green.time_to_change_s = std::numeric_limits<double>::infinity();
  const svr_msgs::msg::TrafficLightArray array =
      ToTrafficLightArrayMsg({red, yellow, green}, msgs::MakeHeader(kStampNs, "virtual_world"));
  ASSERT_EQ(array.lights().size(), 3U);
  EXPECT_EQ(array.lights()[0].id(), "light_w_eb");
  EXPECT_EQ(array.lights()[0].stop_line(), "stop_w_eb");
  EXPECT_EQ(array.lights()[0].state(), svr_msgs::msg::TrafficLight_Constants::STATE_RED);
  EXPECT_EQ(array.lights()[1].state(), svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW);
  EXPECT_EQ(array.lights()[2].state(), svr_msgs::msg::TrafficLight_Constants::STATE_GREEN);
  EXPECT_FLOAT_EQ(array.lights()[0].time_to_change(), 1.25F);
  EXPECT_TRUE(std::isinf(array.lights()[2].time_to_change()));
}

TEST(VirtualWorldConversions, ACollisionIsTheEgosOnTheGround) {
  CollisionEvent contact;
  contact.t_ns = kStampNs;
  contact.other = "cutter";
  contact.position_virtual = Eigen::Vector2d(0.2, -0.7);
  contact.min_ttc_before_s = 0.4;
  const svr_msgs::msg::CollisionEvent message = ToCollisionEventMsg(contact, msgs::MakeHeader(kStampNs, "virtual_world"));
  EXPECT_EQ(msgs::ToNanoseconds(message.header().stamp()), kStampNs);
  EXPECT_EQ(message.first(), "ego");
  EXPECT_EQ(message.other(), "cutter");
  EXPECT_DOUBLE_EQ(message.position().x(), 0.2);
  EXPECT_DOUBLE_EQ(message.position().y(), -0.7);
  EXPECT_DOUBLE_EQ(message.position().z(), 0.0);
  EXPECT_DOUBLE_EQ(message.min_time_to_collision(), 0.4);
}

TEST(VirtualWorldConversions, TheScenarioStateIsPendingUntilTheFinalOutcome) {
  ScenarioStatus status;
  status.phase = ScenarioPhase::kRunning;
  status.time_s = 4.5;
  status.duration_s = 20;
  status.fired_events = {{"cutter/accelerate", 4.0}, {"cutter/cut_in", 4.4}};
  scenario::EpisodeOutcome current;
  current.collisions = 1;
  current.road_exits = 2;
  current.missed_turns = 3;
  current.distance_m = 2.25;
  current.progress_m = 2.0;
  current.min_ttc_s = 0.8;
  const std_msgs::msg::Header header = msgs::MakeHeader(kStampNs, "virtual_world");
  const svr_msgs::msg::ScenarioState running = ToScenarioStateMsg("cut_in", "mocam_city", status, current, std::nullopt, header);
  EXPECT_EQ(running.scenario(), "cut_in");
  EXPECT_EQ(running.world(), "mocam_city");
  EXPECT_EQ(running.phase(), svr_msgs::msg::ScenarioState_Constants::PHASE_RUNNING);
  EXPECT_DOUBLE_EQ(running.scenario_time(), 4.5);
  EXPECT_DOUBLE_EQ(running.duration(), 20.0);
  EXPECT_THAT(running.fired_events(), ElementsAre("cutter/accelerate", "cutter/cut_in"));
  EXPECT_THAT(running.fired_times(), ElementsAre(4.0, 4.4));
  EXPECT_EQ(running.collisions(), 1U);
  EXPECT_EQ(running.road_exits(), 2U);
  EXPECT_EQ(running.missed_turns(), 3U);
  EXPECT_DOUBLE_EQ(running.distance_driven(), 2.25);
  EXPECT_DOUBLE_EQ(running.route_progress(), 2.0);
  EXPECT_DOUBLE_EQ(running.min_time_to_collision(), 0.8);
  EXPECT_EQ(running.outcome(), svr_msgs::msg::ScenarioState_Constants::OUTCOME_PENDING);
  EXPECT_EQ(running.message(), "");

  status.phase = ScenarioPhase::kFinished;
  scenario::EpisodeOutcome failed = current;
  failed.reason = "collision with cutter at 10.7 s";
  const svr_msgs::msg::ScenarioState finished = ToScenarioStateMsg("cut_in", "mocam_city", status, current, failed, header);
  EXPECT_EQ(finished.phase(), svr_msgs::msg::ScenarioState_Constants::PHASE_FINISHED);
  EXPECT_EQ(finished.outcome(), svr_msgs::msg::ScenarioState_Constants::OUTCOME_FAILED);
  EXPECT_EQ(finished.message(), "collision with cutter at 10.7 s");
  scenario::EpisodeOutcome passed;
  passed.passed = true;
  EXPECT_EQ(ToScenarioStateMsg("cut_in", "mocam_city", status, current, passed, header).outcome(),
            svr_msgs::msg::ScenarioState_Constants::OUTCOME_PASSED);
  status.phase = ScenarioPhase::kWaitingForEgo;
  EXPECT_EQ(ToScenarioStateMsg("cut_in", "mocam_city", status, current, std::nullopt, header).phase(),
            svr_msgs::msg::ScenarioState_Constants::PHASE_WAITING_FOR_EGO);
}

}  // namespace
}  // namespace svr::virtual_world
