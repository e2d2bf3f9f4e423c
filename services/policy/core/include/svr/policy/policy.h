#pragma once

// The seam between the policy service and whatever drives: the privileged expert that stands
// in for the paper's human expert in simulation (expert_driver.h), a blind cruise baseline, and
// later the learned conditional-imitation policy (DESIGN.md "IL"). All of them map a
// PolicyInput to a DriveDecision; the node fills the input from topics and publishes the
// decision as svr_msgs DriveCommand. No DDS here (and no torch: the learned policy is
// svr/policy/cil_policy.h, in its own library).
//
// Frames: poses are X_virtual_object in the virtual world frame W (x east, y north, metres,
// yaw rad about +z), the frame of the world file the route was built on.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "svr/scenario/route.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/world.h"

namespace svr::policy {

using scenario::HighLevelCommand;

/// Another road user as a privileged policy sees it.
struct Obstacle {
  std::string id;
  world::Pose2 pose;                                    ///< X_W_obstacle of its footprint centre
  Eigen::Vector2d size = Eigen::Vector2d::Zero();       ///< length (along pose x), width, m
  Eigen::Vector2d velocity_W = Eigen::Vector2d::Zero(); ///< m/s in W
};

/// A camera image as a learned policy sees it.
struct CameraImage {
  /// The pixels, RGB (sensor_msgs rgb8 order); shares its data with whoever filled it (a
  /// cv::Mat header copy), so the filler must not write into it afterwards.
  cv::Mat rgb;
  std::int64_t stamp_ns = 0;  ///< capture time, on the clock of PolicyInput::now_ns
};

/// Everything a policy may look at for one decision.
struct PolicyInput {
  double time_s = 0;
  /// The decision's instant on the clock camera stamps use (the node's clock: sim time under
  /// /clock; the loop's simulated time in the harness), ns. Only read against camera->stamp_ns.
  std::int64_t now_ns = 0;
  world::Pose2 ego_pose;  ///< X_W_base: the rear-axle centre, heading of base x
  double ego_speed_mps = 0;
  /// The route planner's command (a learned policy's branch selector). The expert derives its
  /// own from its route and ignores this.
  HighLevelCommand command = HighLevelCommand::kFollowLane;
  /// The newest camera image (a learned policy's eyes); none before the first. Privileged
  /// drivers ignore it.
  std::optional<CameraImage> camera;
  /// Privileged state, for experts only (empty for a learned policy).
  std::vector<Obstacle> obstacles;
  std::map<std::string, world::LightState> lights;  ///< traffic light id -> state
};

/// What a policy decided.
struct DriveDecision {
  vehicle::ActuatorCommand actuators;
  HighLevelCommand command = HighLevelCommand::kFollowLane;  ///< the command it followed
  std::string reason;  ///< a few words: "cruise", "follow cutter 0.62 m", "red light stop_east"
};

/// A driver. Decide is called at the policy rate with the newest input; implementations may
/// keep state between calls (a route tracker, say) but must be deterministic.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual DriveDecision Decide(const PolicyInput& input) = 0;
  /// The factory name ("expert", "cruise"; "cil" for svr/policy/cil_policy.h).
  virtual std::string name() const = 0;
  /// Whether it reads PolicyInput::obstacles and lights.
  virtual bool privileged() const = 0;
};

/// What the factory may hand a policy.
struct PolicyContext {
  const scenario::Route* route = nullptr;  ///< required by "expert" and "cruise"; copied
  vehicle::VehicleParams params;
  double target_speed_mps = 0.5;  ///< EgoSpec::target_speed_mps
};

/// Names MakePolicy knows, sorted.
std::vector<std::string> PolicyNames();

/// The policy called @p name: "expert" (ExpertDriver with default ExpertConfig and the
/// context's target speed) or "cruise" (CruiseDriver: follows the route at the target speed,
/// blind to obstacles and lights; a baseline that must fail the paper's scenarios).
/// @throws std::invalid_argument for an unknown name, listing the known ones (the learned
///   policy "cil" needs a model: svr/policy/cil_policy.h makes it), or when the policy needs a
///   route and context.route is null.
std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyContext& context);

/// The obstacles of a scenario runner's agents: footprint centre and size, velocity
/// speed * (cos yaw, sin yaw) (the runner's yaw follows the agent's displacement, so a lane
/// change shows as a lateral velocity).
std::vector<Obstacle> ObstaclesFrom(const std::vector<scenario::AgentState>& agents);

/// What a privileged driver sees in a loop without DDS: the runner's time, agents
/// (ObstaclesFrom) and every light of @p world, with the ego's state in that world.
PolicyInput PrivilegedInput(const scenario::ScenarioRunner& runner, const world::World& world,
                            const vehicle::VehicleState& ego);

}  // namespace svr::policy
