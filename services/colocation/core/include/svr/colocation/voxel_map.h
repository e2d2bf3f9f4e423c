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

/// Which voxels a nearest-neighbour query looks at.
enum class NeighbourSearch {
  /// The 27 voxels around the query's: exact within one voxel side.
  kCube27,
  /// The 8 voxels of the 2x2x2 block whose centre is nearest the query (as Faster-LIO's iVox
  /// does with its small neighbourhoods): exact within half a voxel side, about 3x cheaper;
  /// enough for a plane fit among a dense map's nearest points.
  kBlock8,
};

class VoxelHashMap {
 public:
  static constexpr int kMaxNeighbours = 8;
  using Neighbours = std::array<Eigen::Vector3d, kMaxNeighbours>;

  /// @throws std::invalid_argument if voxel_m <= 0 or max_points_per_voxel < 1.
  VoxelHashMap(double voxel_m, int max_points_per_voxel);

  /// Adds points (kept in single precision); a full voxel ignores further points (it already holds enough to fit a
  /// plane, and the map's first points are the best aligned ones).
  void Insert(const std::vector<Eigen::Vector3d>& points);
  /// Forgets every voxel whose first point is farther than @p max_distance_m from @p center.
  void RemoveFarFrom(const Eigen::Vector3d& center, double max_distance_m);
  void Clear();

  /// The up to @p k (<= kMaxNeighbours) nearest points within @p max_distance_m of @p query
  /// among the voxels @p search looks at, nearest first; returns how many were found.
  int Nearest(const Eigen::Vector3d& query, int k, double max_distance_m, Neighbours& out,
              NeighbourSearch search = NeighbourSearch::kCube27) const;

  std::size_t points() const { return points_; }
  std::size_t voxels() const { return voxel_count_; }
  bool empty() const { return points_ == 0; }
  double voxel_m() const { return voxel_m_; }

 private:
  // Open addressing with linear probing in a power-of-two table: a query looks up 27 voxels,
  // and a node-based std::unordered_map spent most of its time on bucket arithmetic and
  // pointer chasing. Each occupied slot owns a block of max_points_per_voxel_ points.
  struct Slot {
    Eigen::Vector3i key = Eigen::Vector3i::Zero();
    std::int32_t count = -1;  ///< points in the voxel; -1: the slot is free
    std::uint32_t block = 0;  ///< the voxel's points start at block * max_points_per_voxel_
  };

  Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p) const;
  std::size_t Home(const Eigen::Vector3i& key) const;
  const Slot* Find(const Eigen::Vector3i& key) const;
  Slot& FindOrAdd(const Eigen::Vector3i& key);
  void Rehash(std::size_t capacity);

  double voxel_m_;
  double inverse_voxel_m_;
  int max_points_per_voxel_;
  std::vector<Slot> slots_;
  std::vector<Eigen::Vector3f> storage_;  ///< single precision: ~4 um at 30 m, half the memory traffic
  int shift_ = 0;  ///< 64 - log2(slots_.size())
  std::size_t voxel_count_ = 0;
  std::size_t points_ = 0;
};

}  // namespace svr::colocation
