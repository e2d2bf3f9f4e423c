#include "world_commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/eval/closed_loop.h"
#include "svr/scenario/episode_monitor.h"
#include "svr/scenario/route.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"
#include "svr/sim/scene.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/perturbation.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"
#include "top_down_map.h"

namespace svr::cli {
namespace {

constexpr double kCameraHeightM = 0.16;   // LIMO camera above the rear-axle ground point
constexpr double kCameraForwardM = 0.12;  // and ahead of it
constexpr double kCameraPitchDownRad = 0.15;
constexpr double kLidarHeightM = 0.2;
constexpr double kDeg = M_PI / 180;

void Save(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write " + path);
  std::printf("wrote %s\n", path.c_str());
}

cv::Mat RgbToBgr(const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

/// Depth in metres as a colour map (near = warm), black where nothing was hit.
cv::Mat ColorDepth(const cv::Mat& depth, double max_m) {
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8U, -255.0 / max_m, 255.0);
  cv::Mat colored;
  cv::applyColorMap(scaled, colored, cv::COLORMAP_TURBO);
  colored.setTo(cv::Scalar(0, 0, 0), depth == 0);
  return colored;
}

/// Instance ids as distinct colours (a fixed hash), black for none.
cv::Mat ColorInstances(const cv::Mat& instances) {
  cv::Mat colored(instances.size(), CV_8UC3);
  for (int v = 0; v < instances.rows; ++v) {
    for (int u = 0; u < instances.cols; ++u) {
      const std::uint32_t id = instances.at<std::uint16_t>(v, u);
      const std::uint32_t h = id * 2654435761U;
      colored.at<cv::Vec3b>(v, u) = id == 0 ? cv::Vec3b(0, 0, 0)
                                            : cv::Vec3b(64 + (h >> 8) % 192, 64 + (h >> 16) % 192, 64 + (h >> 24) % 192);
    }
  }
  return colored;
}

sim::CameraConfig PreviewCamera(int width, int height) {
  sim::CameraConfig config;
  config.width = width;
  config.height = height;
  // A 70° horizontal field of view, as a LIMO's depth camera has roughly.
  config.fx = config.fy = (width / 2.0) / std::tan(35 * kDeg);
  config.cx = (width - 1) / 2.0;
  config.cy = (height - 1) / 2.0;
  config.X_base_camera =
      sim::CameraMountLookingForward(Eigen::Vector3d(kCameraForwardM, 0, kCameraHeightM), kCameraPitchDownRad);
  return config;
}

sim::LidarConfig PreviewLidar() {
  sim::LidarConfig config = sim::LidarConfig::Spinning16();
  config.X_base_lidar.translation() = Eigen::Vector3d(0.05, 0, kLidarHeightM);
  config.min_range_m = 0.15;
  return config;
}

Eigen::Isometry3d BasePose(double x, double y, double yaw) {
  return world::Pose2{x, y, yaw}.ToIsometry();
}

cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat both;
  cv::hconcat(left, right, both);
  return both;
}

// Renders @p scene kRenderRuns times (the first also warms the thread pool) and prints the
// median time.
constexpr int kRenderRuns = 5;
sim::CameraFrame TimedRender(const sim::CameraModel& camera, const sim::Scene& scene,
                             const Eigen::Isometry3d& X_world_base, const char* what) {
  sim::CameraFrame frame;
  std::vector<double> ms;
  for (int i = 0; i < kRenderRuns; ++i) {
    const auto start = std::chrono::steady_clock::now();
    frame = camera.Render(scene, X_world_base);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("%s camera frame %dx%d: %.1f ms (median of %d)\n", what, camera.config().width, camera.config().height,
              ms[ms.size() / 2], kRenderRuns);
  return frame;
}

// An agent of @p kind with the scenario's default size and body material in livery @p livery.
scenario::AgentSpec ShowcaseAgent(world::AgentKind kind, const std::string& livery) {
  scenario::AgentSpec agent;
  agent.kind = kind;
  agent.id = world::ToString(kind);
  if (kind == world::AgentKind::kPedestrian) {
    agent.size = {0.08, 0.08, 0.22};
    agent.material = "agent_pedestrian";
  }
  const std::optional<int> index = world::FindLivery(kind, livery);
  if (!index) {
    throw std::invalid_argument("no " + agent.id + " livery '" + livery + "'; " + agent.id +
                                " liveries: " + world::LiveryNames(kind));
  }
  agent.livery = *index;
  return agent;
}

// The twin with a vehicle 0.8 m ahead of the base, turned 215° to show its front and side, and a
// pedestrian 0.6 m ahead near the right edge of the lane, crossing towards the left.
void RenderAgents(const world::World& twin, const Eigen::Isometry3d& X_virtual_base, const sim::CameraModel& camera,
                  const RenderOptions& options, const std::string& stem) {
  sim::Scene scene(twin);
  const world::InstanceId first = scenario::FirstAgentInstance(twin);
  const scenario::AgentSpec vehicle = ShowcaseAgent(world::AgentKind::kVehicle, options.vehicle_livery);
  const scenario::AgentSpec pedestrian = ShowcaseAgent(world::AgentKind::kPedestrian, options.pedestrian_livery);
  const sim::AgentHandle car = scene.AddAgent(scenario::AppearanceOf(vehicle, twin), first);
  const sim::AgentHandle walker = scene.AddAgent(scenario::AppearanceOf(pedestrian, twin), first + 1);
  scene.SetAgentPose(car, X_virtual_base * BasePose(0.8, 0.05, 215 * kDeg));
  scene.SetAgentPose(walker, X_virtual_base * BasePose(0.6, -0.22, 110 * kDeg));
  const sim::CameraFrame frame = TimedRender(camera, scene, X_virtual_base, "twin with agents");
  Save(stem + "_agents_rgb.png", RgbToBgr(frame.rgb));
  Save(stem + "_agents_instances.png", ColorInstances(frame.instances));
}

}  // namespace

int WorldRender(const RenderOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  const world::World twin = world::LoadWorld(options.world_path);
  const std::string stem = options.out_dir + "/" + twin.name;
  const Eigen::Isometry3d X_virtual_base = BasePose(options.x, options.y, options.yaw_deg * kDeg);
  const sim::CameraModel camera(PreviewCamera(options.width, options.height));

  const sim::Scene twin_scene(twin);
  const sim::CameraFrame twin_frame = TimedRender(camera, twin_scene, X_virtual_base, "twin");
  Save(stem + "_virtual_rgb.png", RgbToBgr(twin_frame.rgb));
  Save(stem + "_virtual_depth.png", ColorDepth(twin_frame.depth, 8.0));
  Save(stem + "_virtual_instances.png", ColorInstances(twin_frame.instances));

  sim::LidarModel lidar(PreviewLidar());
  const sim::LidarScanResult scan = lidar.Scan(twin_scene, X_virtual_base, 0.0);
  MapOverlay overlay;
  overlay.scan = scan.points;
  overlay.X_world_lidar = scan.X_world_lidar;
  vehicle::VehicleState ego;
  ego.x = options.x;
  ego.y = options.y;
  ego.yaw = options.yaw_deg * kDeg;
  overlay.egos.push_back(vehicle::FootprintOf(ego, vehicle::VehicleParams{}));
  overlay.caption = twin.name + ": lidar scan (" + std::to_string(scan.points.size()) + " points) at (" +
                    std::to_string(options.x).substr(0, 5) + ", " + std::to_string(options.y).substr(0, 5) + ")";
  const auto [lo, hi] = ContentBounds(twin);
  Save(stem + "_top_down.png",
       CropTopDown(DrawTopDown(twin, overlay), twin, (lo + hi) / 2, hi.x() - lo.x(), hi.y() - lo.y()));

  if (!options.physical_path.empty()) {
    const world::World physical = world::ApplyPerturbation(twin, world::LoadPerturbation(options.physical_path));
    // The same physical spot: the robot stands where the twin's pose maps to.
    const Eigen::Isometry3d X_physical_base = physical.X_physical_virtual * X_virtual_base;
    const sim::Scene physical_scene(physical);
    const sim::CameraFrame physical_frame = TimedRender(camera, physical_scene, X_physical_base, "physical");
    Save(stem + "_physical_rgb.png", RgbToBgr(physical_frame.rgb));
    Save(stem + "_physical_depth.png", ColorDepth(physical_frame.depth, 8.0));
    Save(stem + "_physical_instances.png", ColorInstances(physical_frame.instances));
    Save(stem + "_virtual_vs_physical.png", SideBySide(RgbToBgr(twin_frame.rgb), RgbToBgr(physical_frame.rgb)));
  }
  if (options.agents) RenderAgents(twin, X_virtual_base, camera, options, stem);
  return 0;
}

namespace {

// The run, one row per control period: the ego, the driver's decision and each agent with its
// gap, time to collision and whether it leads the ego (scenario::LeadsEgo).
void WriteTraceHeader(std::ostream& out, const scenario::ScenarioRunner& runner) {
  out << "t_s,ego_x_m,ego_y_m,ego_yaw_rad,ego_speed_mps,steer,throttle,brake,command,reason";
  for (const auto& agent : runner.agents()) {
    for (const char* field : {"x_m", "y_m", "speed_mps", "gap_m", "ttc_s", "leads"}) out << ',' << agent.id << '_' << field;
  }
  out << '\n';
}

void WriteTraceRow(std::ostream& out, double t_s, const vehicle::VehicleState& ego, const policy::DriveDecision& decision,
                   const scenario::ScenarioRunner& runner, const vehicle::VehicleParams& params) {
  std::string reason = decision.reason;
  std::replace(reason.begin(), reason.end(), ',', ';');
  out << t_s << ',' << ego.x << ',' << ego.y << ',' << ego.yaw << ',' << ego.speed << ',' << decision.actuators.steer
      << ',' << decision.actuators.throttle << ',' << decision.actuators.brake << ','
      << scenario::ToString(decision.command) << ',' << reason;
  for (const auto& agent : runner.agents()) {
    out << ',' << agent.pose.x << ',' << agent.pose.y << ',' << agent.speed_mps << ',' << agent.ego_distance_m << ','
        << agent.time_to_collision_s << ',' << (scenario::LeadsEgo(agent, ego, params) ? 1 : 0);
  }
  out << '\n';
}

}  // namespace

int WorldScenario(const ScenarioOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  // The harness with the expert (what the closed-loop tests and benchmarks drive with); only
  // the ground truth of the physical world is simulated, the pictures are of the twin.
  eval::LoopConfig config;
  config.scenario_path = options.scenario_path;
  config.sim = eval::LoopConfig::TruthOnly();
  config.start_at_rest = false;
  config.driver = "expert";
  config.policy_delay = {options.observation_delay_s, options.decide_every};
  eval::ClosedLoop loop(config);
  const world::World& twin = loop.twin();
  const scenario::Scenario& spec = loop.scenario();
  const vehicle::VehicleParams& params = loop.params();

  // The twin draws the virtual agents only; physical ones are in the loop's physical world.
  sim::Scene scene(twin);
  std::vector<sim::AgentHandle> handles;
  std::vector<std::size_t> twin_agents;  // per handle: its index in the runner's agents
  for (std::size_t i = 0; i < loop.runner().agents().size(); ++i) {
    const auto& agent = loop.runner().agents()[i];
    if (agent.physical) continue;
    handles.push_back(scene.AddAgent(scenario::AppearanceOf(spec.agents[i], twin), agent.instance));
    twin_agents.push_back(i);
  }
  const bool physical_agents = scenario::HasPhysicalAgents(spec);
  const sim::CameraModel camera(PreviewCamera(320, 240));

  std::vector<Eigen::Vector2d> trajectory;
  std::vector<cv::Mat> strip;
  const int total_frames = static_cast<int>(spec.duration_s / options.frame_period_s);
  const int strip_every = std::max(1, total_frames / std::max(1, options.strip_frames));
  int frame = 0;
  double next_frame_t = 0;
  std::printf("scenario %s on %s: %.0f s, %zu agents, driven by the expert\n", spec.name.c_str(), twin.name.c_str(),
              spec.duration_s, spec.agents.size());
  const std::string trace_path = options.out_dir + "/" + spec.name + "_trace.csv";
  std::ofstream trace(trace_path);
  if (!trace) throw std::runtime_error("cannot write " + trace_path);
  WriteTraceHeader(trace, loop.runner());
  while (loop.Step()) {
    const vehicle::VehicleState ego = loop.ego_in_twin();
    trajectory.emplace_back(ego.x, ego.y);
    const scenario::ScenarioRunner& runner = loop.runner();
    WriteTraceRow(trace, loop.time_s(), ego, loop.decision(), runner, params);
    if (runner.time_s() + 1e-9 < next_frame_t) continue;
    MapOverlay overlay;
    overlay.time_s = runner.time_s();
    overlay.trajectory = trajectory;
    overlay.egos.push_back(vehicle::FootprintOf(ego, params));
    for (const auto& agent : runner.agents()) overlay.agents.push_back(agent.footprint);
    char caption[160];
    std::snprintf(caption, sizeof(caption), "%s  t = %.1f s  ego %.2f m/s  %s", spec.name.c_str(), runner.time_s(),
                  ego.speed, loop.decision().reason.substr(0, 40).c_str());
    overlay.caption = caption;
    const cv::Mat full = DrawTopDown(twin, overlay, 40);
    const auto [lo, hi] = ContentBounds(twin);
    const cv::Mat map = CropTopDown(full, twin, (lo + hi) / 2, hi.x() - lo.x(), hi.y() - lo.y());
    char name[64];
    std::snprintf(name, sizeof(name), "/frame_%03d", frame);
    Save(options.out_dir + name + "_top_down.png", map);
    if (options.camera) {
      for (std::size_t i = 0; i < handles.size(); ++i) {
        const auto& pose = runner.agents()[twin_agents[i]].pose;
        Eigen::Isometry3d X = world::Pose2{pose.x, pose.y, pose.yaw}.ToIsometry();
        X.translation().z() = 0;
        scene.SetAgentPose(handles[i], X);
      }
      scene.SetTime(runner.time_s());
      const cv::Mat twin_rgb = RgbToBgr(camera.Render(scene, vehicle::Pose3(ego, 0)).rgb);
      Save(options.out_dir + name + "_camera.png", twin_rgb);
      if (physical_agents) {
        // The physical world's camera (its own look, with the physical agents) beside the twin's.
        const cv::Mat physical_rgb =
            RgbToBgr(camera.Render(loop.physical_sim().scene(), vehicle::Pose3(loop.physical_sim().state(), 0)).rgb);
        Save(options.out_dir + name + "_physical_vs_twin.png", SideBySide(physical_rgb, twin_rgb));
      }
    }
    if (frame % strip_every == 0 && static_cast<int>(strip.size()) < options.strip_frames) {
      // A 6 m x 3 m window around the ego, a little ahead of it, with the time on it.
      const Eigen::Vector2d ahead = Eigen::Vector2d(ego.x, ego.y) + 1.0 * Eigen::Vector2d(std::cos(ego.yaw), std::sin(ego.yaw));
      cv::Mat window = CropTopDown(full, twin, ahead + Eigen::Vector2d(0, 0.5), 6.0, 3.0);
      char time_text[32];
      std::snprintf(time_text, sizeof(time_text), "t = %.1f s", runner.time_s());
      const std::string text(time_text);
      if (!strip.empty() && window.size() != strip.front().size()) cv::resize(window, window, strip.front().size());
      cv::putText(window, text, {6, 112}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
      cv::putText(window, text, {6, 112}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
      cv::line(window, {window.cols - 1, 0}, {window.cols - 1, window.rows - 1}, cv::Scalar(255, 255, 255), 2);
      strip.push_back(window);
    }
    ++frame;
    next_frame_t += options.frame_period_s;
  }
  if (!strip.empty()) {
    cv::Mat row;
    cv::hconcat(strip, row);
    Save(options.out_dir + "/" + spec.name + "_strip.png", row);
  }
  const scenario::ScenarioRunner& runner = loop.runner();
  std::printf("events:");
  for (const auto& event : runner.fired_events()) std::printf(" %s", event.c_str());
  std::printf("\ncollisions: %zu\n", runner.collisions().size());
  for (const auto& collision : runner.collisions()) {
    std::printf("  t = %.2f s: %s with %s\n", collision.time_s, collision.first.c_str(), collision.other.c_str());
  }
  if (physical_agents || !loop.physical_sim().contacts().empty()) {
    std::printf("physical world contacts: %zu\n", loop.physical_sim().contacts().size());
    for (const auto& contact : loop.physical_sim().contacts()) {
      std::printf("  t = %.2f s: ego with %s at %.2f m/s%s\n", contact.time_s, contact.other.c_str(),
                  contact.ego_speed_mps, contact.stopped ? ", stopped" : "");
    }
  }
  std::printf("trace: %s\n", trace_path.c_str());
  const scenario::EpisodeOutcome outcome = loop.monitor().Outcome(0.0);
  std::printf(
      "expert: %.2f m along the route, min time-to-collision %.2f s, min gap %.3f m, min time gap %.2f s, "
      "%d road exits\n",
      outcome.progress_m, outcome.min_ttc_s, outcome.min_gap_m, outcome.min_time_gap_s, outcome.road_exits);
  return 0;
}

}  // namespace svr::cli
