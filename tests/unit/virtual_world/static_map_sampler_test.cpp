#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/sim/scene.h"
#include "svr/virtual_world/static_map_sampler.h"
#include "svr/virtual_world/virtual_world.h"
#include "svr/world/world_loader.h"
#include "virtual_world_test_support.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;

/// A sampled point is on a surface if a ray cast back at it along its normal from 0.5 mm away
/// hits within this of 0.5 mm: hits are exact up to float32 rounding at <= 15 m (~1e-6 m).
/// The probe must start below the next painted layer (1 mm up: road, intersection and
/// marking layers of scene.h): a grazing ray can slip under the edge of a thin layer and
/// sample the one beneath it.
constexpr double kOnSurfaceM = 1e-4;
constexpr double kProbeM = 5e-4;

/// Coarse enough for a test to run in about a second on two cores.
StaticMapConfig TestConfig() {
  StaticMapConfig config;
  config.density_m = 0.05;
  config.viewpoint_spacing_m = 3.0;
  config.max_rays_per_viewpoint = 40'000;
  return config;
}

const world::World& City() {
  static const world::World kCity = world::LoadWorld(SVR_SOURCE_DIR "/deploy/worlds/mocam_city.yaml");
  return kCity;
}

TEST(StaticMapSampler, PointsLieOnStaticSurfaces) {
  const sim::Scene scene(City());
  const StaticMap map = StaticMapSampler(TestConfig()).Sample(City(), scene);
  ASSERT_GT(map.points.size(), 10'000U);
  ASSERT_EQ(map.normals.size(), map.points.size());
  ASSERT_EQ(map.instances.size(), map.points.size());
  std::set<world::InstanceId> objects;
  for (std::size_t i = 0; i < map.points.size(); i += 7) {
    const Eigen::Vector3d p = map.points[i].cast<double>();
    const Eigen::Vector3d n = map.normals[i].cast<double>();
    const auto hit = scene.Intersect(p + kProbeM * n, -n, 1.0);
    ASSERT_TRUE(hit) << "no surface under point " << p.transpose();
    ASSERT_NEAR(hit->distance, kProbeM, kOnSurfaceM) << "point " << p.transpose();
    objects.insert(map.instances[i]);
  }
  // Not only the floor: roads, curbs, buildings, trees and lights were sampled too.
  EXPECT_GT(objects.size(), 20U);
}

TEST(StaticMapSampler, IsDeterministicWhateverTheThreadsAndRespectsTheCap) {
  const sim::Scene scene(City());
  StaticMapConfig config = TestConfig();
  config.max_points = 5000;
  config.threads = 1;
  const StaticMap a = StaticMapSampler(config).Sample(City(), scene);
  config.threads = 3;  // batches of 3 viewpoints, merged in order: the same cloud
  const StaticMap b = StaticMapSampler(config).Sample(City(), scene);
  EXPECT_TRUE(a.capped);
  EXPECT_GT(a.occupied_cells, 5000U);
  ASSERT_EQ(a.points.size(), 5000U);
  ASSERT_EQ(b.points.size(), a.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
  // The kept subset is spread over the map, not one corner of it: its bounding box spans
  // most of the sandbox (17 m x 12 m).
  Eigen::Vector3f lo = a.points[0], hi = a.points[0];
  for (const auto& p : a.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_GT(hi.x() - lo.x(), 14.0F);
  EXPECT_GT(hi.y() - lo.y(), 9.0F);
}

TEST(StaticMapSampler, ThinsToOnePointPerCell) {
  const sim::Scene scene(City());
  const StaticMapConfig config = TestConfig();
  const StaticMap map = StaticMapSampler(config).Sample(City(), scene);
  std::set<std::tuple<long, long, long>> cells;
  for (const auto& p : map.points) {
    cells.emplace(static_cast<long>(std::floor(p.x() / config.density_m)), static_cast<long>(std::floor(p.y() / config.density_m)),
                  static_cast<long>(std::floor(p.z() / config.density_m)));
  }
  EXPECT_EQ(cells.size(), map.points.size());
  EXPECT_FALSE(map.capped);
}

TEST(StaticMapSampler, TheTwinsMapLeavesTheAgentsOut) {
  VirtualWorldConfig config = testing::CutInConfig();
  config.static_map = TestConfig();
  VirtualWorld world(config);
  int ticks = 0;
  testing::Drive(world, ticks, 100);  // the cutter is on the road, visible
  const StaticMap& map = world.StaticMapCloud();
  ASSERT_FALSE(map.points.empty());
  for (world::InstanceId id : map.instances) ASSERT_LT(id, world.first_agent_instance());
  // The agents are visible again afterwards.
  const auto& cutter = world.obstacles()[0];
  const LidarRender scan = world.RenderLidar(0, vehicle::Pose3(testing::BlindEgo(world, world.status().time_s), 0));
  EXPECT_NE(std::find(scan.instances.begin(), scan.instances.end(), cutter.instance), scan.instances.end());
  EXPECT_EQ(&world.StaticMapCloud(), &map);  // cached
}

TEST(StaticMapSampler, RejectsAnInvalidConfigNamingTheField) {
  StaticMapConfig config;
  config.density_m = 0;
  try {
    StaticMapSampler sampler(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("density_m must be > 0, got 0"));
  }
}

}  // namespace
}  // namespace svr::virtual_world
