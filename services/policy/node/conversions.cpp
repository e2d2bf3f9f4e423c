#include "conversions.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "svr/dds/topics.h"
#include "svr/policy/cil_policy.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/TrafficLightArray.h"

namespace svr::policy {

namespace {

world::Pose2 Pose2Of(const Eigen::Isometry3d& X_W_body) {
  const Eigen::Vector3d forward = X_W_body.linear().col(0);
  return {X_W_body.translation().x(), X_W_body.translation().y(), std::atan2(forward.y(), forward.x())};
}

}  // namespace

world::Pose2 ToPose2(const geometry_msgs::msg::Pose& pose) { return Pose2Of(msgs::ToEigen(pose)); }

EgoState ToEgoState(const nav_msgs::msg::Odometry& odom) {
  const Eigen::Isometry3d X_W_base = msgs::ToEigen(odom.pose().pose());
  const double speed = odom.twist().twist().linear().x();
  if (!X_W_base.translation().allFinite() || !std::isfinite(speed)) throw std::invalid_argument("non-finite ego pose");
  EgoState ego;
  ego.stamp_ns = msgs::ToNanoseconds(odom.header().stamp());
  ego.pose = Pose2Of(X_W_base);
  ego.speed_mps = speed;
  return ego;
}

std::vector<Obstacle> ToObstacles(const svr_msgs::msg::ObstacleArray& message) {
  std::vector<Obstacle> obstacles;
  for (const svr_msgs::msg::Obstacle& in : message.obstacles()) {
    Obstacle obstacle;
    obstacle.id = in.id();
    obstacle.pose = ToPose2(in.pose());
    obstacle.size = Eigen::Vector2d(in.size().x(), in.size().y());
    obstacle.velocity_W = Eigen::Vector2d(in.velocity().x(), in.velocity().y());
    obstacles.push_back(obstacle);
  }
  return obstacles;
}

world::LightState ToLightState(std::uint8_t value) {
  switch (value) {
    case svr_msgs::msg::TrafficLight_Constants::STATE_GREEN:
      return world::LightState::kGreen;
    case svr_msgs::msg::TrafficLight_Constants::STATE_YELLOW:
      return world::LightState::kYellow;
    default:
      return world::LightState::kRed;  // unknown values are treated as the safe state
  }
}

bool IsCameraEncoding(const std::string& encoding) { return encoding == "rgb8" || encoding == "bgr8"; }

CameraImage ToCameraImage(const sensor_msgs::msg::Image& image) {
  if (!IsCameraEncoding(image.encoding())) {
    throw std::invalid_argument("camera image encoding '" + image.encoding() + "' is not rgb8 or bgr8");
  }
  CameraImage camera;
  camera.rgb = msgs::RgbFromImage(image, "camera image");
  camera.stamp_ns = msgs::ToNanoseconds(image.header().stamp());
  return camera;
}

const char* ToString(CameraDrop drop) {
  switch (drop) {
    case CameraDrop::kWrongEncoding:
      return "wrong_encoding";
    case CameraDrop::kMalformed:
      return "malformed";
    case CameraDrop::kWrongSize:
      return "wrong_size";
  }
  return "unknown";
}

CameraIntake TakeCameraImage(const sensor_msgs::msg::Image& message) {
  CameraIntake intake;
  if (!IsCameraEncoding(message.encoding())) {
    intake.drop = CameraDrop::kWrongEncoding;
    intake.why = "encoding '" + message.encoding() + "' is not rgb8 or bgr8";
    return intake;
  }
  CameraImage image;
  try {
    image = ToCameraImage(message);
  } catch (const std::exception& error) {
    intake.drop = CameraDrop::kMalformed;
    intake.why = error.what();
    return intake;
  }
  if (const ImageProblem problem = CheckCameraImage(image.rgb); problem != ImageProblem::kNone) {
    intake.drop = CameraDrop::kWrongSize;
    intake.why = std::string(ToString(problem)) + ": " + DescribeCameraImage(image.rgb);
    return intake;
  }
  intake.image = std::move(image);
  return intake;
}

std::uint8_t DriveSourceOf(const std::string& driver) {
  using svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT;
  using svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN;
  using svr_msgs::msg::DriveCommand_Constants::SOURCE_POLICY;
  if (driver == "teleop") return SOURCE_HUMAN;
  return driver == "cil" ? SOURCE_POLICY : SOURCE_EXPERT;
}

svr_msgs::msg::DriveCommand ToDriveCommandMsg(std::int64_t now_ns, const vehicle::ActuatorCommand& actuators,
                                              HighLevelCommand command, std::uint8_t source) {
  svr_msgs::msg::DriveCommand message;
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  message.header().frame_id(dds::frames::kBase);
  message.steer(static_cast<float>(actuators.steer));
  message.throttle(static_cast<float>(actuators.throttle));
  message.brake(static_cast<float>(actuators.brake));
  message.command(static_cast<std::uint8_t>(command));
  message.source(source);
  return message;
}

svr_msgs::msg::RouteCommand ToRouteCommandMsg(const RouteReport& report, std::int64_t now_ns) {
  svr_msgs::msg::RouteCommand message;
  message.command(static_cast<std::uint8_t>(report.command));
  message.junction(report.junction);
  message.distance_to_junction(report.distance_to_junction_m);
  message.route_progress(report.progress_m);
  message.route_length(report.length_m);
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  return message;
}

svr_msgs::msg::EmergencyStop ToJoystickEStopMsg(std::int64_t now_ns, const std::string& source) {
  svr_msgs::msg::EmergencyStop message;
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  message.engaged(true);
  message.reason("e-stop button on the joystick");
  message.source(source);
  return message;
}

svr_msgs::msg::DriveMode ToJoystickDriveModeMsg(std::int64_t now_ns, bool manual, const std::string& node_name) {
  svr_msgs::msg::DriveMode message;
  message.header().stamp(msgs::ToTimeMsg(now_ns));
  message.mode(manual ? svr_msgs::msg::DriveMode_Constants::MODE_MANUAL
                      : svr_msgs::msg::DriveMode_Constants::MODE_AUTO_EXPERT);
  message.requested_by(node_name + " (joystick mode button)");
  return message;
}

}  // namespace svr::policy
