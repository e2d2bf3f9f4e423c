#pragma once

// The camera side of the loop harness (closed_loop.h): per real camera frame of the physical
// world, the twin rendered from the ego's pose in it with the scenario's agents, optionally the
// AR image of the synthesis core, and the labels a dataset needs, in process and deterministic
// for a loop config (seeds included).
//
// A CameraPipeline is a sim::SimSink that decorates the caller's sink: ClosedLoop::Step(&pipeline)
// passes every sample of the physical world on to the next sink unchanged, and each camera
// frame also becomes a CameraSample for the frame callback:
//   1. real:    the physical world's camera frame (PhysicalSim; LoopConfig::sim.camera enabled);
//   2. twin:    the twin with the loop's agents (ClosedLoop::runner(), where its last control
//               step left them: up to one control period old, as the virtual world service's
//               renders are) from X_virtual_base, the true pose carried into the twin
//               (X_physical_virtual^-1 * X_physical_base) unless a PoseSource gives another
//               (a colocation estimate, a modelled error). Same intrinsics and mount as the real
//               camera, grown by the virtual world's overscan margin
//               (virtual_world::VirtualWorldConfig::VirtualCamera()); the sim's scene and
//               camera model, as svr::virtual_world::VirtualWorld renders;
//   3. AR:      with a SynthesisConfig, svr::synthesis::Synthesizer on the real and twin images
//               with the agents' instances as the objects and the ego's speed and steer as
//               MAAF's action ("no registration" = MatcherKind::kNone, "SVR" = kNc + MAAF);
//   4. labels:  the ego in the twin at the latest ground truth, the route planner's command at
//               it (policy::RouteProgress, as the policy node's) and the driver's decision in
//               force (the last one, applied since the last control step).
// The agents are the loop's own, so the driver, the episode monitor and the twin render see one
// set of agents; a VirtualWorld would run a second ScenarioRunner on its own clock.
//
// Frames: P the physical world, V the twin (p_P = X_physical_virtual * p_V), B the base, C the
// camera's optical frame (X_base_camera of LoopConfig::sim.camera_model).
//
// Not thread-safe: it runs on the thread that calls ClosedLoop::Step, as the sink does.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "svr/base/time.h"
#include "svr/eval/closed_loop.h"
#include "svr/policy/control_state.h"
#include "svr/policy/policy.h"
#include "svr/sim/camera.h"
#include "svr/sim/physical_sim.h"
#include "svr/synthesis/synthesizer.h"
#include "svr/vehicle/bicycle.h"

namespace svr::eval {

struct CameraPipelineConfig {
  /// px, [0, 512]: the twin is rendered this far beyond the real image on every side, as the
  /// virtual world service renders it (VirtualWorldConfig::camera_overscan_px, same default).
  int virtual_overscan_px = 32;
  /// The AR stage when set. Its camera is replaced by the loop's real camera (intrinsics and
  /// mount of LoopConfig::sim.camera_model), so that MAAF projects the path with it.
  std::optional<synthesis::SynthesisConfig> synthesis;
  /// m, >= 0: a junction's route command is given this far before it, as the policy node's
  /// route planner gives it (PolicyNodeConfig::announce_distance_m, same default).
  double announce_distance_m = 1.5;

  /// @throws std::invalid_argument naming the field and its value (synthesis: its Validate()).
  void Validate() const;
};

/// The twin as rendered for one real frame.
struct TwinView {
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();    ///< rendered from
  Eigen::Isometry3d X_virtual_camera = Eigen::Isometry3d::Identity();  ///< optical frame
  /// rgb CV_8UC3 (R G B), depth CV_32FC1 (m, 0 = nothing), instances CV_16UC1 (agents from
  /// scenario::FirstAgentInstance); (width + 2 m) x (height + 2 m) for the overscan m.
  sim::CameraFrame frame;
  int overscan_px = 0;
};

/// One real camera frame and what the twin and synthesis make of it.
struct CameraSample {
  Nanoseconds stamp_ns = 0;       ///< the real frame's simulated time (PhysicalSim's clock)
  std::uint64_t frame_index = 0;  ///< 0, 1, ... of the real camera
  double time_s = 0;              ///< loop time of the frame, s (rest included)
  double scenario_time_s = 0;     ///< the runner's time: where the agents shown are

  Eigen::Isometry3d X_physical_camera = Eigen::Isometry3d::Identity();
  /// The physical world's camera: rgb CV_8UC3 (R G B), and the simulator's depth and
  /// instances (virtual agents are the twin's; physical agents are here), of the camera's size.
  sim::CameraFrame real;

  /// Where the twin should be at the frame: X_physical_virtual^-1 * X_physical_base.
  Eigen::Isometry3d X_virtual_base_true = Eigen::Isometry3d::Identity();
  /// None when the PoseSource gave no pose for this frame (then no AR either).
  std::optional<TwinView> twin;
  /// Instance ids of the scenario's virtual agents, in scenario order (what synthesis pastes;
  /// physical agents are in the real image already).
  std::vector<std::uint16_t> agent_instances;

  /// With CameraPipelineConfig::synthesis and a twin view: the AR image (CV_8UC3, the real
  /// camera's size), where objects were pasted, and the report.
  std::optional<synthesis::SynthesisResult> ar;

  /// The ego in the twin at the latest ground truth (ClosedLoop::ego_in_twin()).
  vehicle::VehicleState ego;
  Nanoseconds ego_stamp_ns = 0;  ///< of that ground truth, <= stamp_ns
  /// The route planner at the ego's position: command, next junction, progress.
  policy::RouteReport route;
  /// The driver's decision in force at the frame (default while the robot rests).
  policy::DriveDecision decision;
};

class CameraPipeline : public sim::SimSink {
 public:
  using FrameCallback = std::function<void(const CameraSample&)>;
  /// X_virtual_base to render the twin from at @p stamp_ns, given the true one; nullopt: no
  /// twin view for this frame (a colocation method without an estimate yet).
  using PoseSource = std::function<std::optional<Eigen::Isometry3d>(Nanoseconds stamp_ns,
                                                                     const Eigen::Isometry3d& X_virtual_base_true)>;

  /// @p loop must outlive the pipeline; @p next (may be null) gets every sample first.
  /// @throws std::invalid_argument for the config (Validate), or when the loop's physical
  ///   world has no camera (LoopConfig::sim.camera.enabled is false).
  CameraPipeline(const ClosedLoop& loop, const CameraPipelineConfig& config, FrameCallback on_frame,
                 sim::SimSink* next = nullptr);
  ~CameraPipeline() override;
  CameraPipeline(const CameraPipeline&) = delete;
  CameraPipeline& operator=(const CameraPipeline&) = delete;

  /// Renders the twin from the poses @p source gives; empty: the true pose (the default).
  void SetPoseSource(PoseSource source);

  void OnImu(const sim::ImuEvent& event) override;
  void OnLidar(const sim::LidarEvent& event) override;
  /// Passes @p event on, then builds its CameraSample (recipe above) and calls the callback.
  /// @throws what the Synthesizer throws for its inputs.
  void OnCamera(const sim::CameraEvent& event) override;
  void OnWheelOdometry(const sim::WheelOdometryEvent& event) override;
  void OnGroundTruth(const sim::GroundTruthEvent& event) override;
  void OnClock(Nanoseconds now_ns) override;

  /// The twin's camera: the real one grown by the overscan margin.
  const sim::CameraConfig& virtual_camera() const;
  /// Camera samples delivered so far.
  std::uint64_t frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::eval
