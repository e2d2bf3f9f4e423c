#include "svr/colocation/voxel_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include <Eigen/Eigenvalues>

namespace svr::colocation {

std::optional<Plane> FitPlane(const Eigen::Vector3d* points, int count, double max_thickness_m) {
  if (count < 3) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < count; ++i) centroid += points[i];
  centroid /= count;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d d = points[i] - centroid;
    scatter += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  // Eigenvalues ascending: the normal is the direction of least spread; the other two must
  // span an area, or the "plane" is a line.
  const double min_spread = 1e-6 / count;
  if (eigen.eigenvalues()(1) < min_spread) return std::nullopt;
  Plane plane;
  plane.normal = eigen.eigenvectors().col(0).normalized();
  plane.offset = -plane.normal.dot(centroid);
  for (int i = 0; i < count; ++i) plane.thickness = std::max(plane.thickness, std::abs(plane.SignedDistance(points[i])));
  if (plane.thickness > max_thickness_m) return std::nullopt;
  return plane;
}

namespace {

Eigen::Vector3i Cell(const Eigen::Vector3d& p, double inverse_size) {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inverse_size)),
                         static_cast<int>(std::floor(p.y() * inverse_size)),
                         static_cast<int>(std::floor(p.z() * inverse_size)));
}

}  // namespace

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double voxel_m) {
  if (!(voxel_m > 0)) throw std::invalid_argument("VoxelDownsample: voxel size must be > 0, got " + std::to_string(voxel_m));
  std::unordered_set<Eigen::Vector3i, VoxelKeyHash> seen;
  seen.reserve(points.size());
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size() / 4 + 1);
  const double inverse = 1.0 / voxel_m;
  for (const Eigen::Vector3d& p : points) {
    if (seen.insert(Cell(p, inverse)).second) kept.push_back(p);
  }
  return kept;
}

VoxelHashMap::VoxelHashMap(double voxel_m, int max_points_per_voxel)
    : voxel_m_(voxel_m), max_points_per_voxel_(max_points_per_voxel) {
  if (!(voxel_m > 0)) throw std::invalid_argument("VoxelHashMap: voxel size must be > 0, got " + std::to_string(voxel_m));
  if (max_points_per_voxel < 1) {
    throw std::invalid_argument("VoxelHashMap: max points per voxel must be >= 1, got " +
                                std::to_string(max_points_per_voxel));
  }
}

Eigen::Vector3i VoxelHashMap::VoxelOf(const Eigen::Vector3d& p) const { return Cell(p, 1.0 / voxel_m_); }

void VoxelHashMap::Insert(const std::vector<Eigen::Vector3d>& points) {
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    std::vector<Eigen::Vector3d>& voxel = voxels_[VoxelOf(p)];
    if (static_cast<int>(voxel.size()) >= max_points_per_voxel_) continue;
    if (voxel.empty()) voxel.reserve(static_cast<std::size_t>(max_points_per_voxel_));
    voxel.push_back(p);
    ++points_;
  }
}

void VoxelHashMap::RemoveFarFrom(const Eigen::Vector3d& center, double max_distance_m) {
  const double limit2 = max_distance_m * max_distance_m;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    if (!it->second.empty() && (it->second.front() - center).squaredNorm() > limit2) {
      points_ -= it->second.size();
      it = voxels_.erase(it);
    } else {
      ++it;
    }
  }
}

void VoxelHashMap::Clear() {
  voxels_.clear();
  points_ = 0;
}

int VoxelHashMap::Nearest(const Eigen::Vector3d& query, int k, double max_distance_m, Neighbours& out) const {
  k = std::clamp(k, 0, kMaxNeighbours);
  std::array<double, kMaxNeighbours> best_d2;
  int found = 0;
  const double limit2 = max_distance_m * max_distance_m;
  const Eigen::Vector3i center = VoxelOf(query);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = voxels_.find(center + Eigen::Vector3i(dx, dy, dz));
        if (it == voxels_.end()) continue;
        for (const Eigen::Vector3d& p : it->second) {
          const double d2 = (p - query).squaredNorm();
          if (d2 > limit2) continue;
          if (found == k && d2 >= best_d2[k - 1]) continue;
          // Insertion into the sorted short list.
          int i = found < k ? found++ : k - 1;
          while (i > 0 && best_d2[i - 1] > d2) {
            best_d2[i] = best_d2[i - 1];
            out[i] = out[i - 1];
            --i;
          }
          best_d2[i] = d2;
          out[i] = p;
        }
      }
    }
  }
  return found;
}

}  // namespace svr::colocation
