#include "svr/policy/policy_parameters.h"

#include "svr/policy/policy_node_config.h"

namespace svr::policy {
namespace {

const std::vector<ParameterDoc> kDocs = {
    {"scenario", "scenario file whose route and cruise speed are driven, relative to this file"},
    {"driver",
     "expert, cruise (the expert blind to obstacles and lights), cil (the learned policy on the camera) or teleop "
     "(a joystick or wheel)"},
    {"rate_hz", "drive commands per second, Hz"},
    {"route_command_rate_hz", "route commands per second, Hz"},
    {"announce_distance_m", "a turn is announced this far before its junction, m"},
    {"hold_without_pose",
     "brake while there is no fresh ego pose, so the sim starts standing and colocation can initialise"},
    {"teleop.device", "joystick device (Linux joystick API)"},
    {"teleop.steer_axis", "axis of the steering wheel"},
    {"teleop.invert_steer", "raw negative (wheel left) steers left"},
    {"teleop.steer_gain", "fraction of full lock per unit of wheel travel"},
    {"teleop.throttle_axis", "axis of the throttle pedal"},
    {"teleop.brake_axis", "axis of the brake pedal"},
    {"teleop.throttle_released", "raw throttle axis value at rest"},
    {"teleop.throttle_pressed", "raw throttle axis value fully pressed"},
    {"teleop.brake_released", "raw brake axis value at rest"},
    {"teleop.brake_pressed", "raw brake axis value fully pressed"},
    {"teleop.estop_button", "button that latches the e-stop; -1 = none"},
    {"teleop.mode_button", "button that toggles the drive mode; -1 = none"},
    {"cil.model", "the CIL model archive (its side file beside it, .json), relative to this file; --model overrides"},
    {"cil.image_topic", "camera topic driven on: /svr/ar/camera/image (AR) or /svr/real/camera/image"},
    {"cil.max_image_age_s", "an image older than this is not driven on (the policy brakes), s"},
};

}  // namespace

const std::vector<ParameterDoc>& PolicyParameterDocs() { return kDocs; }

ParameterTableSpec PolicyParameterTable() {
  return {"policy",
          {{"deploy/config/policy.yaml", ""},
           {"deploy/config/policy.teleop.yaml", "where the file has a teleop section, which acts with driver teleop"},
           {"deploy/config/policy.cil.yaml", "where the file has a cil section, which acts with driver cil"}},
          [](const ConfigNode& root) { PolicyNodeConfig::FromConfig(root); },
          kDocs};
}

}  // namespace svr::policy
