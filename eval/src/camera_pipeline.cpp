#include "svr/eval/camera_pipeline.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "svr/sim/scene.h"
#include "svr/virtual_world/virtual_world_config.h"
#include "svr/world/world.h"

namespace svr::eval {

namespace {

constexpr int kMaxOverscanPx = 512;  // VirtualWorldConfig::camera_overscan_px's range

// What the virtual world service renders for this real camera and margin.
sim::CameraConfig VirtualCameraOf(const sim::CameraConfig& real, int overscan_px) {
  virtual_world::VirtualWorldConfig world;
  world.camera = real;
  world.camera_overscan_px = overscan_px;
  return world.VirtualCamera();
}

synthesis::MountedCamera MountedCameraOf(const sim::CameraConfig& camera) {
  synthesis::MountedCamera mounted;
  static_cast<geometry::CameraIntrinsics&>(mounted) = camera;
  mounted.X_base_camera = camera.X_base_camera;
  return mounted;
}

// An agent's pose in the scene: its centre on the ground, as VirtualWorld poses it.
Eigen::Isometry3d AgentGroundPose(const scenario::AgentState& agent) {
  Eigen::Isometry3d X = agent.pose.ToIsometry();
  X.translation().z() = 0;
  return X;
}

}  // namespace

void CameraPipelineConfig::Validate() const {
  if (virtual_overscan_px < 0 || virtual_overscan_px > kMaxOverscanPx) {
    throw std::invalid_argument("CameraPipelineConfig.virtual_overscan_px must be in [0, " +
                                std::to_string(kMaxOverscanPx) + "] px (got " +
                                std::to_string(virtual_overscan_px) + ")");
  }
  if (!std::isfinite(announce_distance_m) || announce_distance_m < 0) {
    throw std::invalid_argument("CameraPipelineConfig.announce_distance_m must be finite and >= 0 (got " +
                                std::to_string(announce_distance_m) + ")");
  }
  if (synthesis) synthesis->Validate();
}

struct CameraPipeline::Impl {
  Impl(const ClosedLoop& loop_in, const CameraPipelineConfig& config_in, FrameCallback on_frame_in,
       sim::SimSink* next_in)
      : loop(loop_in),
        config((config_in.Validate(), config_in)),
        on_frame(std::move(on_frame_in)),
        next(next_in),
        scene(loop.twin()),
        camera(VirtualCameraOf(loop.config().sim.camera_model, config.virtual_overscan_px)),
        route(loop.route(), config.announce_distance_m) {
    const std::vector<scenario::AgentState>& agents = loop.runner().agents();
    for (std::size_t i = 0; i < agents.size(); ++i) {
      if (agents[i].physical) continue;  // in the physical world: the real camera sees it
      // The agent's mesh and livery, as the virtual world service draws it.
      handles.push_back(scene.AddAgent(scenario::AppearanceOf(loop.scenario().agents[i], loop.twin()), agents[i].instance));
      twin_agents.push_back(i);
      agent_instances.push_back(static_cast<std::uint16_t>(agents[i].instance));
    }
    if (config.synthesis) {
      synthesis::SynthesisConfig synthesis = *config.synthesis;
      synthesis.camera = MountedCameraOf(loop.config().sim.camera_model);
      synthesizer.emplace(synthesis);
    }
  }

  // The agents where the loop's runner has them, at its time (traffic lights follow it).
  void PoseAgents() {
    std::vector<std::pair<sim::AgentHandle, Eigen::Isometry3d>> poses;
    for (std::size_t i = 0; i < handles.size(); ++i) {
      poses.emplace_back(handles[i], AgentGroundPose(loop.runner().agents()[twin_agents[i]]));
    }
    if (!poses.empty()) scene.SetAgentPoses(poses);
    scene.SetTime(loop.runner().time_s());
  }

  TwinView RenderTwin(const Eigen::Isometry3d& X_virtual_base, std::uint64_t frame_index) {
    PoseAgents();
    TwinView view;
    view.X_virtual_base = X_virtual_base;
    view.X_virtual_camera = X_virtual_base * camera.config().X_base_camera;
    view.frame = camera.Render(scene, X_virtual_base, frame_index);
    view.overscan_px = config.virtual_overscan_px;
    return view;
  }

  synthesis::SynthesisResult Synthesize(const CameraSample& sample) {
    synthesis::SynthesisInput input;
    input.real_rgb = sample.real.rgb;
    input.virtual_rgb = sample.twin->frame.rgb;
    input.virtual_instances = sample.twin->frame.instances;
    input.virtual_object_ids = agent_instances;
    // The synthesis node takes the virtual depth only for the depth warp, and a real robot
    // has no real depth.
    if (synthesizer->config().depth_warp) input.virtual_depth = sample.twin->frame.depth;
    input.actions = {{sample.ego.speed, sample.ego.steer}};
    return synthesizer->Synthesize(input);
  }

  void OnCamera(const sim::CameraEvent& event) {
    CameraSample sample;
    sample.stamp_ns = event.stamp_ns;
    sample.frame_index = event.frame_index;
    sample.time_s = static_cast<double>(event.stamp_ns - loop.config().sim.start_ns) * 1e-9;
    sample.scenario_time_s = loop.runner().time_s();
    sample.X_physical_camera = event.X_physical_camera;
    sample.real = event.frame;
    const Eigen::Isometry3d X_physical_base =
        event.X_physical_camera * loop.config().sim.camera_model.X_base_camera.inverse();
    sample.X_virtual_base_true = loop.physical_sim().X_physical_virtual().inverse() * X_physical_base;
    sample.agent_instances = agent_instances;

    // The loop keeps the latest ground truth before passing samples on, and ground truth
    // starts with the first sample: there is always one at a camera frame.
    sample.ego = loop.ego_in_twin();
    sample.ego_stamp_ns = loop.truth()->stamp_ns;
    route.Update({sample.ego.x, sample.ego.y});
    sample.route = *route.Report();
    sample.decision = loop.decision();

    const std::optional<Eigen::Isometry3d> X_virtual_base =
        pose_source ? pose_source(event.stamp_ns, sample.X_virtual_base_true) : sample.X_virtual_base_true;
    if (X_virtual_base) {
      sample.twin = RenderTwin(*X_virtual_base, event.frame_index);
      if (synthesizer) sample.ar = Synthesize(sample);
    }
    ++frames;
    if (on_frame) on_frame(sample);
  }

  const ClosedLoop& loop;
  CameraPipelineConfig config;
  FrameCallback on_frame;
  sim::SimSink* next;
  PoseSource pose_source;
  sim::Scene scene;  // the twin, with the agents as instances
  sim::CameraModel camera;
  std::vector<sim::AgentHandle> handles;
  std::vector<std::size_t> twin_agents;  // per handle: its index in the runner's agents (virtual ones only)
  std::vector<std::uint16_t> agent_instances;
  policy::RouteProgress route;
  std::optional<synthesis::Synthesizer> synthesizer;
  std::uint64_t frames = 0;
};

CameraPipeline::CameraPipeline(const ClosedLoop& loop, const CameraPipelineConfig& config, FrameCallback on_frame,
                               sim::SimSink* next) {
  if (!loop.config().sim.camera.enabled) {
    throw std::invalid_argument(
        "CameraPipeline: the loop's physical world has no camera (LoopConfig.sim.camera.enabled is false)");
  }
  impl_ = std::make_unique<Impl>(loop, config, std::move(on_frame), next);
}

CameraPipeline::~CameraPipeline() = default;

void CameraPipeline::SetPoseSource(PoseSource source) { impl_->pose_source = std::move(source); }

void CameraPipeline::OnImu(const sim::ImuEvent& event) {
  if (impl_->next) impl_->next->OnImu(event);
}

void CameraPipeline::OnLidar(const sim::LidarEvent& event) {
  if (impl_->next) impl_->next->OnLidar(event);
}

void CameraPipeline::OnCamera(const sim::CameraEvent& event) {
  if (impl_->next) impl_->next->OnCamera(event);
  impl_->OnCamera(event);
}

void CameraPipeline::OnWheelOdometry(const sim::WheelOdometryEvent& event) {
  if (impl_->next) impl_->next->OnWheelOdometry(event);
}

void CameraPipeline::OnGroundTruth(const sim::GroundTruthEvent& event) {
  if (impl_->next) impl_->next->OnGroundTruth(event);
}

void CameraPipeline::OnClock(Nanoseconds now_ns) {
  if (impl_->next) impl_->next->OnClock(now_ns);
}

const sim::CameraConfig& CameraPipeline::virtual_camera() const { return impl_->camera.config(); }

std::uint64_t CameraPipeline::frames() const { return impl_->frames; }

}  // namespace svr::eval
