#pragma once

// Messages <-> the policy core's types, for the policy node. Time and geometry go through
// common/msgs (svr/msgs/time.h, geometry.h); what is here is the service's own choice of
// fields: the ego and obstacles as planar poses, light states, and the drive, route, e-stop
// and drive-mode messages it sends.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry_msgs/msg/Pose.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/Image.h"
#include "svr/policy/control_state.h"
#include "svr/policy/policy.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveMode.h"
#include "svr_msgs/msg/EmergencyStop.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/RouteCommand.h"

namespace svr::policy {

/// The planar pose of @p pose: its position's x, y and the heading of its x axis about +z.
/// @throws svr::msgs::ConversionError for the orientation, as msgs::ToEigen(Pose).
world::Pose2 ToPose2(const geometry_msgs::msg::Pose& pose);

/// The ego of a /svr/coloc/virtual_odom message: stamp, planar pose (ToPose2), speed
/// twist.linear.x.
/// @throws svr::msgs::ConversionError for the orientation; then std::invalid_argument
///   "non-finite ego pose" for a non-finite position (x, y or z) or speed; then
///   svr::msgs::ConversionError for the stamp.
EgoState ToEgoState(const nav_msgs::msg::Odometry& odom);

/// The obstacles of @p message in its order: id, planar pose, footprint size (x, y) and
/// velocity (x, y). @throws svr::msgs::ConversionError for an orientation, as ToPose2.
std::vector<Obstacle> ToObstacles(const svr_msgs::msg::ObstacleArray& message);

/// The light state of TrafficLight_Constants::STATE_* @p value; unknown values are red, the
/// safe state.
world::LightState ToLightState(std::uint8_t value);

/// Whether the cil driver takes images of @p encoding: rgb8 and bgr8 (converted to RGB).
bool IsCameraEncoding(const std::string& encoding);

/// The RGB pixels of an rgb8 or bgr8 @p image (bgr8 converted; a deep copy either way) and
/// its header stamp. The size is not checked here (CheckCameraImage does).
/// @throws std::invalid_argument "camera image encoding '<e>' is not rgb8 or bgr8";
///   svr::msgs::ConversionError for a malformed image (sizes, step, data) or stamp.
CameraImage ToCameraImage(const sensor_msgs::msg::Image& image);

/// Why a camera message was not taken; the heartbeat counts each kind.
enum class CameraDrop { kWrongEncoding, kMalformed, kWrongSize };
inline constexpr int kCameraDropKinds = 3;

/// "wrong_encoding", "malformed" or "wrong_size": the counter's name.
const char* ToString(CameraDrop drop);

/// A camera message, taken or dropped.
struct CameraIntake {
  std::optional<CameraImage> image;              ///< the image, when taken
  CameraDrop drop = CameraDrop::kWrongEncoding;  ///< otherwise, why not
  std::string why;                               ///< and what was wrong, for the log
};

/// The cil driver's intake: @p message's image if it is rgb8 or bgr8, well formed (sizes,
/// step, data, stamp) and of a size the network's crop takes (CheckCameraImage); otherwise
/// why not. Never throws for a bad message.
CameraIntake TakeCameraImage(const sensor_msgs::msg::Image& message);

/// DriveCommand_Constants::SOURCE_HUMAN for the "teleop" driver, SOURCE_POLICY for "cil" (the
/// learned policy), SOURCE_EXPERT for any other.
std::uint8_t DriveSourceOf(const std::string& driver);

/// The DriveCommand stamped @p now_ns in frame base: @p actuators as floats, @p command and
/// @p source (DriveCommand_Constants::SOURCE_*).
/// @throws svr::msgs::ConversionError as msgs::ToTimeMsg.
svr_msgs::msg::DriveCommand ToDriveCommandMsg(std::int64_t now_ns, const vehicle::ActuatorCommand& actuators,
                                              HighLevelCommand command, std::uint8_t source);

/// The RouteCommand of @p report, stamped @p now_ns.
/// @throws svr::msgs::ConversionError as msgs::ToTimeMsg.
svr_msgs::msg::RouteCommand ToRouteCommandMsg(const RouteReport& report, std::int64_t now_ns);

/// The engaged EmergencyStop of the joystick's e-stop button, from @p source (the node's name).
/// @throws svr::msgs::ConversionError as msgs::ToTimeMsg.
svr_msgs::msg::EmergencyStop ToJoystickEStopMsg(std::int64_t now_ns, const std::string& source);

/// The DriveMode the joystick's mode button requests: MODE_MANUAL if @p manual, else
/// MODE_AUTO_EXPERT, requested by "<node_name> (joystick mode button)".
/// @throws svr::msgs::ConversionError as msgs::ToTimeMsg.
svr_msgs::msg::DriveMode ToJoystickDriveModeMsg(std::int64_t now_ns, bool manual, const std::string& node_name);

}  // namespace svr::policy
