#include "world_commands.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

}  // namespace

int WorldRender(const RenderOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  const world::World twin = world::LoadWorld(options.world_path);
  const std::string stem = options.out_dir + "/" + twin.name;
  const Eigen::Isometry3d X_virtual_base = BasePose(options.x, options.y, options.yaw_deg * kDeg);
  const sim::CameraModel camera(PreviewCamera(options.width, options.height));

  const sim::Scene twin_scene(twin);
  const sim::CameraFrame twin_frame = camera.Render(twin_scene, X_virtual_base);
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
    const sim::CameraFrame physical_frame = camera.Render(physical_scene, X_physical_base);
    Save(stem + "_physical_rgb.png", RgbToBgr(physical_frame.rgb));
    Save(stem + "_physical_depth.png", ColorDepth(physical_frame.depth, 8.0));
    Save(stem + "_physical_instances.png", ColorInstances(physical_frame.instances));
    Save(stem + "_virtual_vs_physical.png", SideBySide(RgbToBgr(twin_frame.rgb), RgbToBgr(physical_frame.rgb)));
  }
  return 0;
}

namespace {

/// A preview driver for pictures: pure pursuit along the start lane at the target speed,
/// braking for anything in its lane ahead. Not the expert policy (that is the policy service).
class PreviewDriver {
 public:
  PreviewDriver(const scenario::Scenario& scenario, const world::World& world, const vehicle::VehicleParams& params)
      : path_(world::LaneTravelPath(*world.FindRoad(scenario.ego.start.lane.road), scenario.ego.start.lane.lane)),
        target_speed_(scenario.ego.target_speed_mps), params_(params) {}

  vehicle::ActuatorCommand Command(const vehicle::VehicleState& ego, const std::vector<scenario::AgentState>& agents) const {
    constexpr double kLookaheadM = 0.5;
    constexpr double kStopGapM = 0.45;
    const double s = path_.Project({ego.x, ego.y}).s_m;
    const Eigen::Vector2d target = path_.PointAt(s + kLookaheadM);
    const double alpha = std::atan2(target.y() - ego.y, target.x() - ego.x) - ego.yaw;
    const double steer = std::atan2(2 * params_.wheelbase_m * std::sin(alpha), kLookaheadM);
    double desired = target_speed_;
    for (const auto& agent : agents) {
      const world::PathProjection p = path_.Project(agent.footprint.center);
      const double gap = p.s_m - s;
      if (std::abs(p.lateral_m) < 0.3 && gap > 0 && gap < kStopGapM + 0.5) {
        desired = std::min(desired, std::max(0.0, (gap - kStopGapM) * 1.5));
      }
    }
    vehicle::ActuatorCommand command;
    command.steer = std::clamp(steer / params_.max_steer_rad, -1.0, 1.0);
    const double error = desired - ego.speed;
    command.throttle = std::clamp(error * 2.0, 0.0, 1.0);
    command.brake = std::clamp(-error * 2.0, 0.0, 1.0);
    return command;
  }

 private:
  world::LanePath path_;
  double target_speed_;
  vehicle::VehicleParams params_;
};

}  // namespace

int WorldScenario(const ScenarioOptions& options) {
  std::filesystem::create_directories(options.out_dir);
  const auto [world_path, physical_path] = scenario::ScenarioWorldPaths(options.scenario_path);
  const world::World twin = world::LoadWorld(world_path);
  const scenario::Scenario spec = scenario::LoadScenario(options.scenario_path, twin);
  const vehicle::VehicleParams params;
  const vehicle::BicycleModel model(params);

  // Agents get instance ids above every static object's.
  world::InstanceId first_agent = 1;
  for (world::InstanceId id = 1; id < 60000; ++id) {
    if (twin.ObjectIdOf(id).empty()) {
      first_agent = id;
      break;
    }
  }
  scenario::ScenarioRunner runner(spec, twin, params, first_agent);
  sim::Scene scene(twin);
  std::vector<sim::AgentHandle> handles;
  for (const auto& agent : runner.agents()) {
    handles.push_back(scene.AddAgent(agent.size, twin.MaterialNamed(spec.agents[handles.size()].material), agent.instance));
  }
  const sim::CameraModel camera(PreviewCamera(320, 240));
  const PreviewDriver driver(spec, twin, params);

  vehicle::VehicleState ego = scenario::ScenarioRunner::InitialEgoState(spec, twin, params);
  constexpr double kDt = 0.02;
  std::vector<Eigen::Vector2d> trajectory;
  std::vector<cv::Mat> strip;
  const int total_frames = static_cast<int>(spec.duration_s / options.frame_period_s);
  const int strip_every = std::max(1, total_frames / std::max(1, options.strip_frames));
  int frame = 0;
  double next_frame_t = 0;
  std::printf("scenario %s on %s: %.0f s, %zu agents\n", spec.name.c_str(), twin.name.c_str(), spec.duration_s,
              spec.agents.size());
  while (!runner.finished()) {
    if (runner.time_s() + 1e-9 >= next_frame_t) {
      MapOverlay overlay;
      overlay.time_s = runner.time_s();
      overlay.trajectory = trajectory;
      overlay.egos.push_back(vehicle::FootprintOf(ego, params));
      for (const auto& agent : runner.agents()) overlay.agents.push_back(agent.footprint);
      char caption[128];
      std::snprintf(caption, sizeof(caption), "%s  t = %.1f s  ego %.2f m/s", spec.name.c_str(), runner.time_s(),
                    ego.speed);
      overlay.caption = caption;
      const cv::Mat full = DrawTopDown(twin, overlay, 40);
      const auto [lo, hi] = ContentBounds(twin);
      const cv::Mat map = CropTopDown(full, twin, (lo + hi) / 2, hi.x() - lo.x(), hi.y() - lo.y());
      char name[64];
      std::snprintf(name, sizeof(name), "/frame_%03d", frame);
      Save(options.out_dir + name + "_top_down.png", map);
      if (options.camera) {
        for (std::size_t i = 0; i < handles.size(); ++i) {
          const auto& pose = runner.agents()[i].pose;
          Eigen::Isometry3d X = world::Pose2{pose.x, pose.y, pose.yaw}.ToIsometry();
          X.translation().z() = 0;
          scene.SetAgentPose(handles[i], X);
        }
        scene.SetTime(runner.time_s());
        Save(options.out_dir + name + "_camera.png", RgbToBgr(camera.Render(scene, vehicle::Pose3(ego, 0)).rgb));
      }
      if (frame % strip_every == 0 && static_cast<int>(strip.size()) < options.strip_frames) {
        // A 6 m x 3 m window around the ego, a little ahead of it, with the time on it.
        const Eigen::Vector2d ahead = Eigen::Vector2d(ego.x, ego.y) + 1.0 * Eigen::Vector2d(std::cos(ego.yaw), std::sin(ego.yaw));
        cv::Mat window = CropTopDown(full, twin, ahead + Eigen::Vector2d(0, 0.5), 6.0, 3.0);
        char time_text[32];
        std::snprintf(time_text, sizeof(time_text), "t = %.1f s", runner.time_s());
        const std::string caption(time_text);
        if (!strip.empty() && window.size() != strip.front().size()) cv::resize(window, window, strip.front().size());
        cv::putText(window, caption, {6, 112}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
        cv::putText(window, caption, {6, 112}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
        cv::line(window, {window.cols - 1, 0}, {window.cols - 1, window.rows - 1}, cv::Scalar(255, 255, 255), 2);
        strip.push_back(window);
      }
      ++frame;
      next_frame_t += options.frame_period_s;
    }
    ego = model.Step(ego, driver.Command(ego, runner.agents()), kDt);
    trajectory.emplace_back(ego.x, ego.y);
    runner.Step(kDt, ego);
  }
  if (!strip.empty()) {
    cv::Mat row;
    cv::hconcat(strip, row);
    Save(options.out_dir + "/" + spec.name + "_strip.png", row);
  }
  std::printf("events:");
  for (const auto& event : runner.fired_events()) std::printf(" %s", event.c_str());
  std::printf("\ncollisions: %zu\n", runner.collisions().size());
  for (const auto& collision : runner.collisions()) {
    std::printf("  t = %.2f s: %s with %s\n", collision.time_s, collision.first.c_str(), collision.other.c_str());
  }
  return 0;
}

}  // namespace svr::cli
