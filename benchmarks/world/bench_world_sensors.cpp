// svr_bench_world: the world engine's ray-cast sensors. Scene build time, a 16 x 1800 lidar
// scan and a 320 x 240 RGB + depth + instance frame (with shadows) on a representative track,
// then scaling with 100 / 1 000 / 10 000 random boxes. Prints markdown; with --write-docs
// <file> it replaces the section "## World engine sensors" of that file (creating the file or
// the section if absent) and keeps every other section.
//
// Worlds are built in code (no world file), seeded, so every run traces the same rays.

#include "svr/base/cli.h"
#include "docs_section.h"
#include "latency.h"
#include "machine.h"
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/sim/camera.h"
#include "svr/sim/lidar.h"
#include "svr/sim/scene.h"
#include "svr/world/perturbation.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world.h"
#include "svr/world/world_loader.h"

namespace {

using svr::sim::CameraConfig;
using svr::sim::CameraModel;
using svr::sim::LidarConfig;
using svr::sim::LidarModel;
using svr::sim::Scene;
namespace world = svr::world;

constexpr const char* kSectionHeading = "## World engine sensors";

// Targets from the issue, on the project's 2-core machine.
constexpr double kScanTargetMs = 3.0;
constexpr double kFrameTargetMs = 10.0;

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Stats {
  double median = 0;
  double p90 = 0;
  double min = 0;
};

Stats Summarise(const std::vector<double>& ms) {
  const auto at = [&](double q) { return svr::bench::Percentile(ms, q); };
  return {at(0.5), at(0.9), *std::min_element(ms.begin(), ms.end())};
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

world::Material Mat(const std::string& name, Eigen::Vector3f color, double reflectivity,
                    world::Pattern pattern = world::Pattern::kSolid, double scale = 0.1,
                    Eigen::Vector3f pattern_color = {0.3F, 0.3F, 0.3F}) {
  world::Material m;
  m.name = name;
  m.base_color = color;
  m.reflectivity = reflectivity;
  m.pattern = pattern;
  m.pattern_scale_m = scale;
  m.pattern_color = pattern_color;
  m.pattern_contrast = 0.6;
  return m;
}

world::World BaseWorld() {
  world::World w;
  w.name = "bench";
  w.ground_size_m = 50;
  w.ground_instance = 1;
  for (const auto& m :
       {Mat("ground", {0.35F, 0.45F, 0.3F}, 0.3, world::Pattern::kNoise, 0.5, {0.25F, 0.3F, 0.2F}),
        Mat("asphalt", {0.15F, 0.15F, 0.16F}, 0.1, world::Pattern::kNoise, 0.05),
        Mat("marking", {0.9F, 0.9F, 0.88F}, 0.8), Mat("wall", {0.7F, 0.65F, 0.6F}, 0.7),
        Mat("building", {0.6F, 0.4F, 0.3F}, 0.5, world::Pattern::kChecker, 0.2,
            {0.3F, 0.2F, 0.15F}),
        Mat("pole", {0.4F, 0.4F, 0.45F}, 0.5), Mat("car", {0.8F, 0.1F, 0.1F}, 0.9)}) {
    w.materials[m.name] = m;
  }
  return w;
}

world::InstanceId NextId(const world::World& w) {
  return static_cast<world::InstanceId>(2 + w.roads.size() + w.intersections.size() +
                                        w.stop_lines.size() + w.walls.size() + w.boxes.size() +
                                        w.cylinders.size() + w.traffic_lights.size());
}

// A rounded-rectangle loop road (16 x 10 m, corner radius 2 m) with an intersection on its
// bottom side, a stop line and a traffic light; walls around the 30 m arena; 200 boxes and 30
// poles scattered off the road.
world::World TrackWorld(int boxes, std::uint64_t seed) {
  world::World w = BaseWorld();
  world::Road loop;
  loop.id = "loop";
  loop.closed = true;
  loop.lanes = 2;
  loop.lane_width_m = 0.45;
  const double hx = 8;
  const double hy = 5;
  const double r = 2;
  const std::pair<double, double> corners[4] = {
      {hx - r, -(hy - r)}, {hx - r, hy - r}, {-(hx - r), hy - r}, {-(hx - r), -(hy - r)}};
  for (int c = 0; c < 4; ++c) {
    for (int k = 0; k <= 8; ++k) {
      const double a = -M_PI / 2 + c * M_PI / 2 + k * (M_PI / 2) / 8;
      loop.centerline.emplace_back(corners[c].first + r * std::cos(a),
                                   corners[c].second + r * std::sin(a));
    }
  }
  loop.instance = NextId(w);
  w.roads.push_back(loop);
  world::Intersection x;
  x.id = "x";
  x.center = {0, -hy};
  x.size_m = 1.2;
  x.instance = NextId(w);
  w.intersections.push_back(x);
  world::StopLine stop;
  stop.id = "stop";
  stop.road = "loop";
  stop.s_m = 3;
  stop.instance = NextId(w);
  w.stop_lines.push_back(stop);
  world::TrafficLight light;
  light.id = "tl";
  light.pose.x = 3;
  light.pose.y = -hy - 0.6;
  light.pose.yaw = M_PI;
  light.phases = {{world::LightState::kGreen, 5},
                  {world::LightState::kYellow, 1},
                  {world::LightState::kRed, 4}};
  light.instance = NextId(w);
  w.traffic_lights.push_back(light);
  world::Wall arena;
  arena.id = "arena";
  arena.polyline = {{-15, -15}, {15, -15}, {15, 15}, {-15, 15}};
  arena.closed = true;
  arena.height_m = 1.0;
  arena.thickness_m = 0.2;
  arena.instance = NextId(w);
  w.walls.push_back(arena);

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> place(-14, 14);
  std::uniform_real_distribution<double> size(0.2, 1.5);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  const auto off_road = [&](double px, double py) {
    return std::abs(px) > hx + 1 || std::abs(py) > hy + 1 ||
           (std::abs(px) < hx - 1.5 && std::abs(py) < hy - 1.5);
  };
  while (static_cast<int>(w.boxes.size()) < boxes) {
    world::Box b;
    b.pose.x = place(rng);
    b.pose.y = place(rng);
    if (!off_road(b.pose.x, b.pose.y)) continue;
    b.pose.yaw = yaw(rng);
    b.size = Eigen::Vector3d(size(rng), size(rng), size(rng));
    b.id = "box" + std::to_string(w.boxes.size());
    b.instance = NextId(w);
    w.boxes.push_back(b);
  }
  for (int i = 0; i < 30;) {
    world::Cylinder c;
    c.center = {place(rng), place(rng)};
    if (!off_road(c.center.x(), c.center.y())) continue;
    c.id = "pole" + std::to_string(i++);
    c.radius_m = 0.05;
    c.height_m = 1.2;
    c.instance = NextId(w);
    w.cylinders.push_back(c);
  }
  return w;
}

// The ground and N random boxes over the 50 m square: the scaling series.
world::World RandomBoxesWorld(int boxes, std::uint64_t seed) {
  world::World w = BaseWorld();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> place(-24, 24);
  std::uniform_real_distribution<double> size(0.2, 1.0);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  for (int i = 0; i < boxes; ++i) {
    world::Box b;
    b.pose.x = place(rng);
    b.pose.y = place(rng);
    if (std::hypot(b.pose.x, b.pose.y) < 1.5) {  // keep the sensor's spot free
      --i;
      continue;
    }
    b.pose.yaw = yaw(rng);
    b.size = Eigen::Vector3d(size(rng), size(rng), size(rng));
    b.id = "box" + std::to_string(i);
    b.instance = static_cast<world::InstanceId>(2 + i % 60000);
    w.boxes.push_back(b);
  }
  return w;
}

// The base drives along the loop's bottom straight at 1 m/s.
Eigen::Isometry3d BaseAt(double t_s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(-4 + 1.0 * t_s, -5.2, 0);
  return X;
}

LidarConfig BenchLidar(int threads) {
  LidarConfig c = LidarConfig::Spinning16();
  c.X_base_lidar.translation() = Eigen::Vector3d(0, 0, 0.25);
  c.threads = threads;
  return c;
}

CameraConfig BenchCamera(int threads) {
  CameraConfig c;
  c.X_base_camera = svr::sim::CameraMountLookingForward({0.1, 0, 0.15}, 0.15);
  c.threads = threads;
  return c;
}

using PoseAt = std::function<Eigen::Isometry3d(double)>;

Stats TimeScans(const Scene& scene, int threads, int count, std::size_t* points = nullptr,
                const PoseAt& pose_at = BaseAt) {
  LidarModel lidar(BenchLidar(threads));
  for (int i = 0; i < 3; ++i) lidar.Scan(scene, pose_at, 0.1 * i);  // warm up
  std::vector<double> ms;
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    const auto scan = lidar.Scan(scene, pose_at, 0.1 * i);
    ms.push_back(MsSince(t0));
    if (points != nullptr) *points = scan.points.size();
  }
  return Summarise(ms);
}

Stats TimeFrames(const Scene& scene, int threads, int count, const PoseAt& pose_at = BaseAt) {
  CameraModel camera(BenchCamera(threads));
  for (int i = 0; i < 3; ++i) camera.Render(scene, pose_at(0.1 * i), static_cast<std::uint64_t>(i));
  std::vector<double> ms;
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    camera.Render(scene, pose_at(0.1 * i), static_cast<std::uint64_t>(i));
    ms.push_back(MsSince(t0));
  }
  return Summarise(ms);
}

Stats TimeBuilds(const world::World& w, int count) {
  std::vector<double> ms;
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    const Scene scene(w);
    ms.push_back(MsSince(t0));
  }
  return Summarise(ms);
}

void SaveImages(const Scene& scene, const Eigen::Isometry3d& X_world_base,
                const std::string& prefix) {
  CameraModel camera(BenchCamera(0));
  const svr::sim::CameraFrame frame = camera.Render(scene, X_world_base);
  cv::Mat bgr;
  cv::cvtColor(frame.rgb, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(prefix + "_rgb.png", bgr);
  cv::Mat depth;
  frame.depth.convertTo(depth, CV_8U, 255.0 / 20.0);
  cv::imwrite(prefix + "_depth.png", depth);
  cv::Mat ids;
  frame.instances.convertTo(ids, CV_8U, 37.0);  // spread ids over grey levels
  cv::applyColorMap(ids, ids, cv::COLORMAP_JET);
  cv::imwrite(prefix + "_instances.png", ids);
}

// A deployed world file: where its first road's lane 0 starts, driving along it at 0.5 m/s.
PoseAt LaneStart(const world::World& w) {
  if (w.roads.empty()) return [](double) { return Eigen::Isometry3d::Identity(); };
  const world::LanePath lane = world::LaneTravelPath(w.roads.front(), 0);
  return [lane](double t_s) {
    const double s = 0.5 * t_s;
    const Eigen::Vector2d p = lane.PointAt(s);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(lane.HeadingAt(s), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
    return X;
  };
}

struct WorldRow {
  std::string label;
  std::string error;  // non-empty: the world could not be loaded
  double load_ms = 0;
  double build_ms = 0;
  std::size_t triangles = 0;
  Stats scan;
  Stats frame;
};

WorldRow MeasureWorldFile(const std::string& label, const std::function<world::World()>& load,
                          int scans, int frames, const std::string& images) {
  WorldRow row;
  row.label = label;
  try {
    const auto t0 = Clock::now();
    const world::World w = load();
    row.load_ms = MsSince(t0);
    const auto t1 = Clock::now();
    const Scene scene(w);
    row.build_ms = MsSince(t1);
    row.triangles = scene.StaticTriangleCount();
    const PoseAt pose_at = LaneStart(w);
    row.scan = TimeScans(scene, 0, scans, nullptr, pose_at);
    row.frame = TimeFrames(scene, 0, frames, pose_at);
    if (!images.empty()) {
      std::string name = label;
      std::replace(name.begin(), name.end(), '/', '_');
      SaveImages(scene, pose_at(0), images + "/" + name);
    }
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_world: ray-cast sensor timings of the world engine"};
  std::string docs;
  std::string images;
  int scans = 50;
  int frames = 50;
  app.add_option("--write-docs", docs,
                 "replace the '## World engine sensors' section of this file");
  app.add_option("--scans", scans, "lidar scans per measurement")->check(CLI::PositiveNumber);
  app.add_option("--frames", frames, "camera frames per measurement")->check(CLI::PositiveNumber);
  app.add_option("--save-images", images, "write the track's RGB, depth and instance images here");
  std::string worlds_dir = std::string(SVR_SOURCE_DIR) + "/deploy/worlds";
  std::vector<std::string> world_names = {"agx_indoor", "mocam_city"};
  app.add_option("--worlds-dir", worlds_dir, "directory of the deployed world files");
  app.add_option("--worlds", world_names, "world files (<name>.yaml, <name>.physical.yaml) to time");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;

  const std::string command = svr::bench::CommandLine(argc, argv);
  const unsigned nproc = std::thread::hardware_concurrency();

  // The representative track.
  const world::World track = TrackWorld(200, 7);
  const Stats build = TimeBuilds(track, 5);
  Scene scene(track);
  // A few agents, as a scenario would have: they make rays traverse the two-level hierarchy.
  std::vector<svr::sim::AgentHandle> agents;
  for (int i = 0; i < 8; ++i) {
    agents.push_back(scene.AddAgent({0.45, 0.3, 0.2}, track.materials.at("car"),
                                    static_cast<world::InstanceId>(1000 + i)));
  }
  std::vector<double> update_ms;
  for (int k = 0; k < 50; ++k) {
    std::vector<std::pair<svr::sim::AgentHandle, Eigen::Isometry3d>> poses;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.translation() = Eigen::Vector3d(-6 + 1.5 * static_cast<double>(i) + 0.01 * k, 4.8, 0);
      poses.emplace_back(agents[i], X);
    }
    const auto t0 = Clock::now();
    scene.SetAgentPoses(poses);
    update_ms.push_back(MsSince(t0));
  }
  const Stats update = Summarise(update_ms);

  std::size_t scan_points = 0;
  const Stats scan1 = TimeScans(scene, 1, scans);
  const Stats scan2 = TimeScans(scene, 0, scans, &scan_points);
  const Stats frame1 = TimeFrames(scene, 1, frames);
  const Stats frame2 = TimeFrames(scene, 0, frames);
  world::World physical = track;
  physical.camera_effects.noise_sigma = 0.02;
  physical.camera_effects.blur_sigma_px = 0.8;
  physical.camera_effects.exposure_gain = 1.1;
  physical.camera_effects.gamma = 1.2;
  const Scene physical_scene(physical);
  const Stats frame_effects = TimeFrames(physical_scene, 0, frames);
  LidarModel planar(LidarConfig::Planar2D());
  std::vector<double> planar_ms;
  for (int i = 0; i < scans; ++i) {
    const auto t0 = Clock::now();
    planar.Scan(scene, BaseAt, 0.1 * i);
    planar_ms.push_back(MsSince(t0));
  }
  const Stats planar_scan = Summarise(planar_ms);
  if (!images.empty()) SaveImages(scene, BaseAt(0), images + "/track");
  std::vector<WorldRow> world_rows;
  for (const auto& name : world_names) {
    const std::string twin = worlds_dir + "/" + name + ".yaml";
    const std::string perturbation = worlds_dir + "/" + name + ".physical.yaml";
    world_rows.push_back(MeasureWorldFile(
        name, [&] { return world::LoadWorld(twin); }, scans, frames, images));
    world_rows.push_back(MeasureWorldFile(
        name + " physical", [&] { return world::LoadPhysicalWorld(twin, perturbation); }, scans,
        frames, images));
  }

  std::ostringstream out;
  out << kSectionHeading << "\n\n"
      << "Ray-cast sensors of the world engine (`common/sim`, Embree 3.13.5 via `svr_sim`): scene "
         "build, a 16 x 1800 spinning-lidar scan (`LidarConfig::Spinning16()`, 28 800 rays, the "
         "base moving at 1 m/s so every column is cast from its own pose) and a 320 x 240 camera "
         "frame (RGB + depth + instance ids, Lambert shading, one shadow ray per sunlit pixel, "
         "material patterns). Rays are traced in 16-wide Embree packets (`rtcIntersect16` / "
         "`rtcOccluded16`), work split over threads with TBB in fixed blocks, so outputs are "
         "identical for any thread count. Times are wall-clock per call, median and 90th "
         "percentile of "
      << scans << " scans / " << frames << " frames after 3 warm-up calls.\n\n"
      << "Command: `" << command << "` (from the repository root) on " << svr::bench::UtcMinuteNow()
      << ", `nproc` = " << nproc << " (" << svr::bench::CpuModel() << "), shared machine.\n\n"
      << "Track world: 50 m ground, a 2-lane loop road with markings, an intersection, a stop "
         "line, "
         "a traffic light, arena walls, 200 boxes, 30 poles — "
      << scene.StaticTriangleCount() << " static triangles — plus 8 agent boxes.\n\n"
      << "| measurement | threads | median ms | p90 ms | target |\n"
      << "|---|---|---|---|---|\n"
      << "| scene build (triangulate + BVH) | all | " << Fixed(build.median, 2) << " | "
      << Fixed(build.p90, 2) << " | – |\n"
      << "| move 8 agents (`SetAgentPoses`, top-level commit) | all | " << Fixed(update.median, 3)
      << " | " << Fixed(update.p90, 3) << " | – |\n"
      << "| lidar 16 x 1800 scan (" << scan_points << " returns) | 1 | " << Fixed(scan1.median, 2)
      << " | " << Fixed(scan1.p90, 2) << " | < " << kScanTargetMs << " |\n"
      << "| lidar 16 x 1800 scan | " << nproc << " | " << Fixed(scan2.median, 2) << " | "
      << Fixed(scan2.p90, 2) << " | < " << kScanTargetMs << " |\n"
      << "| lidar 2-D 720-column scan (`Planar2D()`) | " << nproc << " | "
      << Fixed(planar_scan.median, 3) << " | " << Fixed(planar_scan.p90, 3) << " | – |\n"
      << "| camera 320 x 240 frame, shadows | 1 | " << Fixed(frame1.median, 2) << " | "
      << Fixed(frame1.p90, 2) << " | < " << kFrameTargetMs << " |\n"
      << "| camera 320 x 240 frame, shadows | " << nproc << " | " << Fixed(frame2.median, 2)
      << " | " << Fixed(frame2.p90, 2) << " | < " << kFrameTargetMs << " |\n"
      << "| camera frame + camera effects (noise, blur, exposure, gamma) | " << nproc << " | "
      << Fixed(frame_effects.median, 2) << " | " << Fixed(frame_effects.p90, 2) << " | – |\n\n";

  out << "Deployed worlds (`deploy/worlds/<name>.yaml`; physical: with `<name>.physical.yaml` "
         "applied, which adds camera effects): load = `LoadWorld` / `LoadPhysicalWorld`, build = "
         "`Scene` construction (one run each); scan and frame from the start of the first road's "
         "lane 0, driving along it at 0.5 m/s, all threads.\n\n"
      << "| world | load ms | build ms | static triangles | scan median ms | scan p90 ms | "
         "frame median ms | frame p90 ms |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : world_rows) {
    if (!row.error.empty()) {
      out << "| " << row.label << " | failed: " << row.error << " | | | | | | |\n";
      continue;
    }
    out << "| " << row.label << " | " << Fixed(row.load_ms, 2) << " | " << Fixed(row.build_ms, 2)
        << " | " << row.triangles << " | " << Fixed(row.scan.median, 2) << " | "
        << Fixed(row.scan.p90, 2) << " | " << Fixed(row.frame.median, 2) << " | "
        << Fixed(row.frame.p90, 2) << " |\n";
  }
  out << "\n";

  out << "Choices behind these numbers, from development runs (not re-measured here): "
         "16-ray packets trace ~1.6x faster than `rtcIntersect1` for both sensors; "
         "`RTC_BUILD_QUALITY_MEDIUM` builds 2-4x faster than `HIGH` and traces as fast; with the "
         "static triangles attached to the top-level scene instead of instanced, every agent move "
         "rebuilt them (~30 ms at 10 000 boxes), so the static scene is instanced and built once.\n\n";

  out << "Scaling with object count: the ground plus N random boxes (0.2-1 m, random yaw) over "
         "the 50 m square, sensors at the centre, all threads; build is the median of 3.\n\n"
      << "| boxes | static triangles | build ms | scan median ms | scan p90 ms | frame median ms | "
         "frame p90 ms |\n"
      << "|---|---|---|---|---|---|---|\n";
  for (const int n : {100, 1000, 10000}) {
    const world::World w = RandomBoxesWorld(n, 11);
    const Stats b = TimeBuilds(w, 3);
    const Scene s(w);
    const Stats sc = TimeScans(s, 0, scans);
    const Stats fr = TimeFrames(s, 0, frames);
    out << "| " << n << " | " << s.StaticTriangleCount() << " | " << Fixed(b.median, 2) << " | "
        << Fixed(sc.median, 2) << " | " << Fixed(sc.p90, 2) << " | " << Fixed(fr.median, 2) << " | "
        << Fixed(fr.p90, 2) << " |\n";
  }
  const std::string section = out.str();
  std::cout << section;
  if (!docs.empty()) {
    svr::bench::WriteDocsSection(docs, section);
    std::cout << "\nwrote section '" << kSectionHeading << "' of " << docs << "\n";
  }
  return 0;
}
