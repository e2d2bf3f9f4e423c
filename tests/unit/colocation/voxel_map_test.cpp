#include "svr/colocation/voxel_map.h"

#include <algorithm>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace svr::colocation {
namespace {

TEST(FitPlane, FitsATiltedPlaneAndRejectsLinesAndThickSets) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1).normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 5; ++i) points.push_back(Eigen::Vector3d(1, 2, 3) + 0.1 * (i % 3) * u + 0.07 * i * v);
  const auto plane = FitPlane(points.data(), 5, 0.01);
  ASSERT_TRUE(plane);
  EXPECT_NEAR(std::abs(plane->normal.dot(n)), 1.0, 1e-9);
  EXPECT_NEAR(plane->SignedDistance(Eigen::Vector3d(1, 2, 3)), 0.0, 1e-9);

  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 5; ++i) line.push_back(0.1 * i * u);
  EXPECT_FALSE(FitPlane(line.data(), 5, 0.01));

  points[2] += 0.05 * n;  // 5 cm off the plane: too thick for a 1 cm limit
  EXPECT_FALSE(FitPlane(points.data(), 5, 0.01));
  EXPECT_TRUE(FitPlane(points.data(), 5, 0.1));
  EXPECT_FALSE(FitPlane(points.data(), 2, 0.1));
}

TEST(VoxelHashMap, NearestMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), 0.2 * u(rng));
  VoxelHashMap map(0.2, 1000);
  map.Insert(points);
  EXPECT_EQ(map.points(), points.size());
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d query(0.8 * u(rng), 0.8 * u(rng), 0.1 * u(rng));
    VoxelHashMap::Neighbours found;
    const int n = map.Nearest(query, 5, 0.2, found);
    std::vector<double> d;
    for (const auto& p : points) {
      if ((p - query).norm() <= 0.2) d.push_back((p - query).norm());
    }
    std::sort(d.begin(), d.end());
    ASSERT_EQ(n, std::min<int>(5, static_cast<int>(d.size())));
    for (int i = 0; i < n; ++i) EXPECT_DOUBLE_EQ((found[i] - query).norm(), d[i]);
  }
}

TEST(VoxelHashMap, BoundsPointsPerVoxelAndForgetsFarVoxels) {
  VoxelHashMap map(1.0, 3);
  map.Insert({{0.1, 0.1, 0.1}, {0.2, 0.2, 0.2}, {0.3, 0.3, 0.3}, {0.4, 0.4, 0.4}, {10.5, 0.5, 0.5}});
  EXPECT_EQ(map.points(), 4u);  // the 4th point of the first voxel was refused
  EXPECT_EQ(map.voxels(), 2u);
  map.RemoveFarFrom(Eigen::Vector3d::Zero(), 5.0);
  EXPECT_EQ(map.points(), 3u);
  EXPECT_EQ(map.voxels(), 1u);
  map.Insert({{NAN, 0, 0}});
  EXPECT_EQ(map.points(), 3u);
  EXPECT_THROW(VoxelHashMap(0.0, 3), std::invalid_argument);
  EXPECT_THROW(VoxelHashMap(0.1, 0), std::invalid_argument);
}

TEST(VoxelDownsample, KeepsOnePointPerVoxelInOrder) {
  const auto kept = VoxelDownsample({{0.01, 0, 0}, {0.02, 0, 0}, {0.15, 0, 0}, {0.03, 0.01, 0}}, 0.1);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_DOUBLE_EQ(kept[0].x(), 0.01);
  EXPECT_DOUBLE_EQ(kept[1].x(), 0.15);
  EXPECT_THROW(VoxelDownsample({}, -1), std::invalid_argument);
}

}  // namespace
}  // namespace svr::colocation
