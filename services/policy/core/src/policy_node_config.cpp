#include "svr/policy/policy_node_config.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "svr/policy/policy.h"

namespace svr::policy {

namespace {

/// Raw axis values a pedal's released and pressed ends may take (linux/joystick.h's range).
constexpr int kMinAxisValue = -32767;
constexpr int kMaxAxisValue = 32767;

std::int64_t PeriodNsOf(double rate_hz) { return static_cast<std::int64_t>(1e9 / rate_hz); }

/// A relative @p path resolved against the folder of the file @p node came from.
std::string RelativeToFile(const ConfigNode& node, std::string path) {
  if (!path.empty() && std::filesystem::path(path).is_relative() && !node.Origin().empty()) {
    path = (std::filesystem::path(node.Origin()).parent_path() / path).lexically_normal().string();
  }
  return path;
}

constexpr double kMaxImageAgeLimitS = 10.0;  // CilPolicyConfig::Validate's bound

}  // namespace

std::int64_t PolicyNodeConfig::ControlPeriodNs() const { return PeriodNsOf(rate_hz); }

std::int64_t PolicyNodeConfig::RouteCommandPeriodNs() const { return PeriodNsOf(route_command_rate_hz); }

PolicyNodeConfig PolicyNodeConfig::FromConfig(const ConfigNode& root) {
  PolicyNodeConfig config;
  config.scenario_path = RelativeToFile(root, root.Get<std::string>("scenario"));
  config.driver = root.Get<std::string>("driver", config.driver);
  const std::vector<std::string> names = PolicyNames();
  if (config.driver != "teleop" && config.driver != "cil" &&
      std::find(names.begin(), names.end(), config.driver) == names.end()) {
    std::string known;
    for (const std::string& name : names) known += name + ", ";
    throw root.Error("driver", "'" + config.driver + "' is not a driver: use " + known + "cil or teleop");
  }
  config.rate_hz = root.GetInRange<double>("rate_hz", 1.0, 1000.0, config.rate_hz);
  config.route_command_rate_hz = root.GetInRange<double>("route_command_rate_hz", 0.1, 1000.0, config.route_command_rate_hz);
  config.announce_distance_m = root.GetInRange<double>("announce_distance_m", 0.0, 100.0, config.announce_distance_m);
  config.hold_without_pose = root.Get<bool>("hold_without_pose", config.hold_without_pose);
  if (auto teleop = root.OptionalChild("teleop")) {
    constexpr int kLastInput = JoystickState::kMaxInputs - 1;
    config.joystick_device = teleop->Get<std::string>("device", config.joystick_device);
    TeleopConfig& t = config.teleop;
    t.steer_axis = teleop->GetInRange<int>("steer_axis", 0, kLastInput, t.steer_axis);
    t.invert_steer = teleop->Get<bool>("invert_steer", t.invert_steer);
    t.steer_gain = teleop->GetInRange<double>("steer_gain", 0.01, 100.0, t.steer_gain);
    t.throttle_axis = teleop->GetInRange<int>("throttle_axis", 0, kLastInput, t.throttle_axis);
    t.brake_axis = teleop->GetInRange<int>("brake_axis", 0, kLastInput, t.brake_axis);
    t.throttle.released = teleop->GetInRange<int>("throttle_released", kMinAxisValue, kMaxAxisValue, t.throttle.released);
    t.throttle.pressed = teleop->GetInRange<int>("throttle_pressed", kMinAxisValue, kMaxAxisValue, t.throttle.pressed);
    t.brake.released = teleop->GetInRange<int>("brake_released", kMinAxisValue, kMaxAxisValue, t.brake.released);
    t.brake.pressed = teleop->GetInRange<int>("brake_pressed", kMinAxisValue, kMaxAxisValue, t.brake.pressed);
    // -1: no button.
    t.estop_button = teleop->GetInRange<int>("estop_button", -1, kLastInput, t.estop_button);
    t.mode_button = teleop->GetInRange<int>("mode_button", -1, kLastInput, t.mode_button);
    try {
      t.Validate();
    } catch (const std::invalid_argument& error) {
      throw teleop->Error("device", std::string("teleop mapping: ") + error.what());
    }
  }
  if (auto cil = root.OptionalChild("cil")) {
    CilNodeConfig& c = config.cil;
    c.model_path = RelativeToFile(*cil, cil->Get<std::string>("model", c.model_path));
    c.image_topic = cil->Get<std::string>("image_topic", c.image_topic);
    if (c.image_topic != kArImageTopic && c.image_topic != kRealImageTopic) {
      throw cil->Error("image_topic", "'" + c.image_topic + "' is not a camera topic: use " + kArImageTopic +
                                          " (AR) or " + kRealImageTopic + " (real)");
    }
    // Open at 0: an image of age 0 is as new as it gets, so 0 would never drive.
    c.max_image_age_s = cil->GetInRange<double>("max_image_age_s", 1e-3, kMaxImageAgeLimitS, c.max_image_age_s);
  }
  root.RejectUnknownKeys();
  return config;
}

PolicyNodeConfig PolicyNodeConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

}  // namespace svr::policy
