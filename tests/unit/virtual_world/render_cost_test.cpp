// Measures what the twin's sensors cost on this machine (the numbers go to the report, not
// into assertions: timing is not correctness). Spinning16 lidar and a 320 x 240 camera on
// deploy/worlds/mocam_city.yaml from the cut-in's ego pose, single-threaded and with the
// default thread count (all cores).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "virtual_world_test_support.h"

namespace svr::virtual_world {
namespace {

using Clock = std::chrono::steady_clock;

/// Median of @p runs calls of @p f, ms.
template <class F>
double MedianMs(int runs, F&& f) {
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

TEST(VirtualWorldRenderCost, PrintsLidarAndCameraTimes) {
  for (int threads : {1, 0}) {
    VirtualWorldConfig config = testing::CutInConfig();
    config.lidar = VirtualWorldConfig::DefaultLidar();  // Spinning16
    config.camera = VirtualWorldConfig::DefaultCamera();  // 320 x 240, rendered with the overscan margin
    config.lidar.threads = threads;
    config.camera.threads = threads;
    VirtualWorld world(config);
    int ticks = 0;
    testing::Drive(world, ticks, 100);
    const Eigen::Isometry3d X = vehicle::Pose3(testing::BlindEgo(world, world.status().time_s), 0);
    std::size_t points = 0;
    const double lidar_ms = MedianMs(5, [&] { points = world.RenderLidar(0, X).points.size(); });
    const double camera_ms = MedianMs(5, [&] { world.RenderCamera(0, X); });
    std::printf("[render cost] threads=%s  RenderLidar(Spinning16, %zu points) %.1f ms  RenderCamera(%dx%d) %.1f ms\n",
                threads == 0 ? "default(all cores)" : "1", points, lidar_ms, config.VirtualCamera().width,
                config.VirtualCamera().height, camera_ms);
    RecordProperty(threads == 0 ? "lidar_ms_default" : "lidar_ms_1thread", std::to_string(lidar_ms));
    RecordProperty(threads == 0 ? "camera_ms_default" : "camera_ms_1thread", std::to_string(camera_ms));
    EXPECT_GT(points, 1000U);
  }
}

TEST(VirtualWorldRenderCost, PrintsTheDefaultStaticMapsCost) {
  VirtualWorld world(testing::CutInConfig());  // static_map defaults: 2 cm, 2 M points
  const auto start = Clock::now();
  const StaticMap& map = world.StaticMapCloud();
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  std::printf("[render cost] StaticMapCloud(default): %zu viewpoints, %zu rays, %zu cells, %zu points%s, %.0f ms\n",
              map.viewpoints, map.rays_cast, map.occupied_cells, map.points.size(), map.capped ? " (capped)" : "", ms);
  EXPECT_LE(map.points.size(), world.config().static_map.max_points);
}

}  // namespace
}  // namespace svr::virtual_world
