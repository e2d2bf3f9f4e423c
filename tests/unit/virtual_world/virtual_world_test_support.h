#pragma once

// Shared set-up of the virtual world tests: deploy/scenarios/cut_in.yaml with a scripted,
// blind ego driving straight along its lane at 0.5 m/s from the scenario's initial state.

#include <cmath>
#include <cstdint>
#include <string>

#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/bicycle.h"
#include "svr/virtual_world/virtual_world.h"

namespace svr::virtual_world::testing {

inline constexpr std::int64_t kMs = 1'000'000;
/// Service clock at the first tick: far from 0, as a real clock is.
inline constexpr std::int64_t kT0Ns = 1'700'000'000'000'000'000;
inline constexpr std::int64_t kTickNs = 20 * kMs;  // 50 Hz
inline constexpr double kEgoSpeedMps = 0.5;

inline std::string CutInPath() { return SVR_SOURCE_DIR "/deploy/scenarios/cut_in.yaml"; }

inline VirtualWorldConfig CutInConfig() {
  VirtualWorldConfig config;
  config.scenario_path = CutInPath();
  config.lidar.threads = 2;
  config.camera.threads = 2;
  return config;
}

/// The blind ego: the scenario's initial state moved along its heading at 0.5 m/s for
/// @p t_s seconds (main_ew is straight, so this stays on the lane centre).
inline vehicle::VehicleState BlindEgo(const VirtualWorld& world, double t_s) {
  vehicle::VehicleState ego = scenario::ScenarioRunner::InitialEgoState(world.scenario(), world.twin(), world.config().ego);
  ego.x += kEgoSpeedMps * t_s * std::cos(ego.yaw);
  ego.y += kEgoSpeedMps * t_s * std::sin(ego.yaw);
  ego.speed = kEgoSpeedMps;
  ego.t = t_s;
  return ego;
}

inline PoseSample PoseOf(const vehicle::VehicleState& ego, std::int64_t t_ns) {
  PoseSample pose = PoseSample::AtRest(t_ns, vehicle::Pose3(ego, 0));
  pose.v_virtual_base = ego.speed * Eigen::Vector3d(std::cos(ego.yaw), std::sin(ego.yaw), 0);
  return pose;
}

/// Ticks @p world at 50 Hz from scenario time `ticks_done * 20 ms` for @p ticks ticks. Tick
/// k (from 0) is at service time kT0Ns + k * kTickNs and scenario time k * 20 ms.
inline void Drive(VirtualWorld& world, int& ticks_done, int ticks) {
  for (int i = 0; i < ticks; ++i, ++ticks_done) {
    const double t_s = ticks_done * 0.02;
    const std::int64_t t_ns = kT0Ns + ticks_done * kTickNs;
    world.Step(t_ns, PoseOf(BlindEgo(world, t_s), t_ns));
  }
}

}  // namespace svr::virtual_world::testing
