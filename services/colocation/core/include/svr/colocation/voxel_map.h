#pragma once

// A local point map for scan matching: points hashed into cubic voxels (as in KISS-ICP), a
// bounded number per voxel. Inserting a point and finding the neighbours of a query point
// cost O(1) (the query looks at the 27 voxels around it); forgetting far voxels costs
// O(number of voxels) and is done once per scan at most. Plus the k-NN plane fit the
// point-to-plane residuals use, and voxel downsampling of a scan.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace svr::colocation {

/// A plane n . p + offset = 0, |n| = 1, fitted to a few points.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  double thickness = 0;  ///< m, largest distance of a fitted point from the plane

  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// The least-squares plane through @p count points (at least 3), or nullopt when they do not
/// define one: collinear or coincident (the two largest spreads must both exceed 1 mm^2 /
/// count), or thicker than @p max_thickness_m.
std::optional<Plane> FitPlane(const Eigen::Vector3d* points, int count, double max_thickness_m);

/// One point per occupied voxel of side @p voxel_m (the first one seen, so the result keeps
/// real measurements and their order). @throws std::invalid_argument if voxel_m <= 0.
std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double voxel_m);

/// Hash of an integer voxel key (the three-prime XOR of Teschner et al., as in KISS-ICP).
struct VoxelKeyHash {
  std::size_t operator()(const Eigen::Vector3i& v) const {
    return static_cast<std::size_t>(static_cast<std::uint32_t>(v.x()) * 73856093u ^
                                    static_cast<std::uint32_t>(v.y()) * 19349669u ^
                                    static_cast<std::uint32_t>(v.z()) * 83492791u);
  }
};

class VoxelHashMap {
 public:
  static constexpr int kMaxNeighbours = 8;
  using Neighbours = std::array<Eigen::Vector3d, kMaxNeighbours>;

  /// @throws std::invalid_argument if voxel_m <= 0 or max_points_per_voxel < 1.
  VoxelHashMap(double voxel_m, int max_points_per_voxel);

  /// Adds points; a full voxel ignores further points (it already holds enough to fit a
  /// plane, and the map's first points are the best aligned ones).
  void Insert(const std::vector<Eigen::Vector3d>& points);
  /// Forgets every voxel whose first point is farther than @p max_distance_m from @p center.
  void RemoveFarFrom(const Eigen::Vector3d& center, double max_distance_m);
  void Clear();

  /// The up to @p k (<= kMaxNeighbours) nearest points within @p max_distance_m of @p query
  /// among the 27 voxels around it, nearest first; returns how many were found.
  int Nearest(const Eigen::Vector3d& query, int k, double max_distance_m, Neighbours& out) const;

  std::size_t points() const { return points_; }
  std::size_t voxels() const { return voxels_.size(); }
  bool empty() const { return points_ == 0; }
  double voxel_m() const { return voxel_m_; }

 private:
  Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p) const;

  double voxel_m_;
  int max_points_per_voxel_;
  std::unordered_map<Eigen::Vector3i, std::vector<Eigen::Vector3d>, VoxelKeyHash> voxels_;
  std::size_t points_ = 0;
};

}  // namespace svr::colocation
