#include "svr/colocation/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace svr::colocation {
namespace {

// The map keeps points in single precision: within ~1e-7 relative of what was inserted.
constexpr double kStoredPrecisionM = 1e-6;

// The map's k nearest within radius_m of query must be the brute-force k nearest of
// expected_points (their distances, nearest first). Returns how many the map found.
int ExpectNearestAsBruteForce(const VoxelHashMap& map, const std::vector<Eigen::Vector3d>& expected_points,
                               const Eigen::Vector3d& query, double radius_m, NeighbourSearch search) {
  VoxelHashMap::Neighbours found;
  const int n = map.Nearest(query, 5, radius_m, found, search);
  std::vector<double> d;
  for (const auto& p : expected_points) {
    if ((p - query).norm() <= radius_m) d.push_back((p - query).norm());
  }
  std::sort(d.begin(), d.end());
  EXPECT_EQ(n, std::min<int>(5, static_cast<int>(d.size())));
  for (int i = 0; i < std::min<int>(n, static_cast<int>(d.size())); ++i) {
    EXPECT_NEAR((found[i] - query).norm(), d[i], kStoredPrecisionM);
  }
  return n;
}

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
    ExpectNearestAsBruteForce(map, points, query, 0.2, NeighbourSearch::kCube27);
  }
}

// The 8-voxel search is exact within half a voxel side, wherever the query sits in its voxel.
TEST(VoxelHashMap, Block8SearchIsExactWithinHalfAVoxel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 4000; ++i) points.emplace_back(u(rng), u(rng), 0.3 * u(rng));
  VoxelHashMap map(0.2, 1000);
  map.Insert(points);
  int compared = 0;
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d query(0.8 * u(rng), 0.8 * u(rng), 0.2 * u(rng));
    compared += ExpectNearestAsBruteForce(map, points, query, 0.1, NeighbourSearch::kBlock8);
  }
  EXPECT_GT(compared, 1000);
  // Beyond half a voxel it may miss points the 27-voxel search finds, never invent any.
  const Eigen::Vector3d query(0.05, 0.05, 0.0);  // a quarter voxel from the voxel's corner
  VoxelHashMap::Neighbours cube, block;
  const int n27 = map.Nearest(query, 8, 0.2, cube, NeighbourSearch::kCube27);
  const int n8 = map.Nearest(query, 8, 0.2, block, NeighbourSearch::kBlock8);
  ASSERT_GT(n8, 0);
  EXPECT_LE(n8, n27);
  EXPECT_GE((block[0] - query).norm(), (cube[0] - query).norm());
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

// Enough voxels that the table grows several times, then a forget that rebuilds it: every
// query still sees exactly the points a brute-force search over the kept voxels sees.
TEST(VoxelHashMap, StaysExactThroughGrowthAndForgetting) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-6, 6);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 40000; ++i) points.emplace_back(u(rng), u(rng), 0.05 * u(rng));
  VoxelHashMap map(0.1, 2);
  map.Insert(points);
  EXPECT_GT(map.voxels(), 10000u);
  const Eigen::Vector3d center(1, -1, 0);
  map.RemoveFarFrom(center, 3.0);
  // What must remain: per voxel, the first two points inserted, if the first is within 3 m.
  std::vector<Eigen::Vector3d> kept;
  {
    struct Cell {
      int count = 0;
      bool keep = false;
    };
    std::map<std::tuple<int, int, int>, Cell> cells;
    for (const auto& p : points) {
      const auto key = std::make_tuple(static_cast<int>(std::floor(p.x() / 0.1)), static_cast<int>(std::floor(p.y() / 0.1)),
                                       static_cast<int>(std::floor(p.z() / 0.1)));
      Cell& cell = cells[key];
      if (cell.count == 0) cell.keep = (p - center).norm() <= 3.0;
      if (cell.count++ < 2 && cell.keep) kept.push_back(p);
    }
  }
  EXPECT_EQ(map.points(), kept.size());
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query = center + Eigen::Vector3d(0.8 * u(rng) / 2, 0.8 * u(rng) / 2, 0.02 * u(rng));
    ExpectNearestAsBruteForce(map, kept, query, 0.1, NeighbourSearch::kCube27);
  }
  map.Clear();
  EXPECT_TRUE(map.empty());
  VoxelHashMap::Neighbours none;
  EXPECT_EQ(map.Nearest(center, 5, 0.5, none), 0);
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
