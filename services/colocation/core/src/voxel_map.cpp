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
  // The closed-form 3x3 solver: several times faster than the iterative one, and in double
  // precision exact enough for centred scatter matrices of points a few metres across.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(scatter);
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
    : voxel_m_(voxel_m), inverse_voxel_m_(1.0 / voxel_m), max_points_per_voxel_(max_points_per_voxel) {
  if (!(voxel_m > 0)) throw std::invalid_argument("VoxelHashMap: voxel size must be > 0, got " + std::to_string(voxel_m));
  if (max_points_per_voxel < 1) {
    throw std::invalid_argument("VoxelHashMap: max points per voxel must be >= 1, got " +
                                std::to_string(max_points_per_voxel));
  }
  Rehash(1024);
}

Eigen::Vector3i VoxelHashMap::VoxelOf(const Eigen::Vector3d& p) const { return Cell(p, inverse_voxel_m_); }

std::size_t VoxelHashMap::Home(const Eigen::Vector3i& key) const {
  // Fibonacci hashing of the Teschner hash: its high bits index the table, so neighbouring
  // voxels spread over it.
  const std::uint64_t h = static_cast<std::uint64_t>(VoxelKeyHash()(key)) * 0x9E3779B97F4A7C15ull;
  return static_cast<std::size_t>(h >> shift_);
}

const VoxelHashMap::Slot* VoxelHashMap::Find(const Eigen::Vector3i& key) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = Home(key);; i = (i + 1) & mask) {
    const Slot& slot = slots_[i];
    if (slot.count < 0) return nullptr;
    if (slot.key == key) return &slot;
  }
}

VoxelHashMap::Slot& VoxelHashMap::FindOrAdd(const Eigen::Vector3i& key) {
  // At most half full, so probes stay short and a free slot always ends a probe.
  if (2 * (voxel_count_ + 1) > slots_.size()) Rehash(2 * slots_.size());
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = Home(key);; i = (i + 1) & mask) {
    Slot& slot = slots_[i];
    if (slot.count >= 0) {
      if (slot.key == key) return slot;
      continue;
    }
    slot.key = key;
    slot.count = 0;
    slot.block = static_cast<std::uint32_t>(voxel_count_);
    storage_.resize((voxel_count_ + 1) * static_cast<std::size_t>(max_points_per_voxel_));
    ++voxel_count_;
    return slot;
  }
}

void VoxelHashMap::Rehash(std::size_t capacity) {
  std::vector<Slot> old = std::move(slots_);
  slots_.assign(capacity, Slot{});
  shift_ = 64 - static_cast<int>(std::log2(static_cast<double>(capacity)));
  const std::size_t mask = capacity - 1;
  for (const Slot& slot : old) {
    if (slot.count < 0) continue;
    std::size_t i = Home(slot.key);
    while (slots_[i].count >= 0) i = (i + 1) & mask;
    slots_[i] = slot;
  }
}

void VoxelHashMap::Insert(const std::vector<Eigen::Vector3d>& points) {
  const std::size_t per_voxel = static_cast<std::size_t>(max_points_per_voxel_);
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    Slot& voxel = FindOrAdd(VoxelOf(p));
    if (voxel.count >= max_points_per_voxel_) continue;
    storage_[voxel.block * per_voxel + static_cast<std::size_t>(voxel.count)] = p.cast<float>();
    ++voxel.count;
    ++points_;
  }
}

void VoxelHashMap::RemoveFarFrom(const Eigen::Vector3d& center, double max_distance_m) {
  // Rebuilt from the voxels that stay: linear probing has no cheap single-slot erase, and this
  // runs at most once per scan.
  const double limit2 = max_distance_m * max_distance_m;
  const std::size_t per_voxel = static_cast<std::size_t>(max_points_per_voxel_);
  std::vector<Slot> old = std::move(slots_);
  std::vector<Eigen::Vector3f> old_storage = std::move(storage_);
  std::size_t kept = 0;
  for (const Slot& slot : old) {
    if (slot.count >= 0 && (old_storage[slot.block * per_voxel].cast<double>() - center).squaredNorm() <= limit2) ++kept;
  }
  std::size_t capacity = 1024;
  while (capacity < 2 * (kept + 1)) capacity *= 2;
  slots_.assign(capacity, Slot{});
  shift_ = 64 - static_cast<int>(std::log2(static_cast<double>(capacity)));
  storage_.assign(kept * per_voxel, Eigen::Vector3f::Zero());
  voxel_count_ = 0;
  points_ = 0;
  const std::size_t mask = capacity - 1;
  for (const Slot& slot : old) {
    if (slot.count < 0) continue;
    const Eigen::Vector3f* first = &old_storage[slot.block * per_voxel];
    if ((first->cast<double>() - center).squaredNorm() > limit2) continue;
    std::size_t i = Home(slot.key);
    while (slots_[i].count >= 0) i = (i + 1) & mask;
    slots_[i] = {slot.key, slot.count, static_cast<std::uint32_t>(voxel_count_)};
    std::copy(first, first + slot.count, storage_.begin() + static_cast<std::ptrdiff_t>(voxel_count_ * per_voxel));
    ++voxel_count_;
    points_ += static_cast<std::size_t>(slot.count);
  }
}

void VoxelHashMap::Clear() {
  slots_.clear();
  storage_.clear();
  voxel_count_ = 0;
  points_ = 0;
  Rehash(1024);
}

int VoxelHashMap::Nearest(const Eigen::Vector3d& query, int k, double max_distance_m, Neighbours& out,
                          NeighbourSearch search) const {
  k = std::clamp(k, 0, kMaxNeighbours);
  if (k == 0) return 0;
  // Single precision: a voxel's points fit one cache line, and the search is memory-bound.
  std::array<float, kMaxNeighbours> best_d2;
  int found = 0;
  const float limit2 = static_cast<float>(max_distance_m * max_distance_m);
  const Eigen::Vector3f query_f = query.cast<float>();
  const std::size_t per_voxel = static_cast<std::size_t>(max_points_per_voxel_);
  const auto visit = [&](const Eigen::Vector3i& key) {
    const Slot* voxel = Find(key);
    if (voxel == nullptr) return;
    const Eigen::Vector3f* points = &storage_[voxel->block * per_voxel];
    for (int j = 0; j < voxel->count; ++j) {
      const float d2 = (points[j] - query_f).squaredNorm();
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
      out[i] = points[j].cast<double>();
    }
  };
  const Eigen::Vector3d scaled = query * inverse_voxel_m_;
  const Eigen::Vector3i center(static_cast<int>(std::floor(scaled.x())), static_cast<int>(std::floor(scaled.y())),
                               static_cast<int>(std::floor(scaled.z())));
  if (search == NeighbourSearch::kCube27) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) visit(center + Eigen::Vector3i(dx, dy, dz));
      }
    }
  } else {
    // Towards the nearer face on each axis.
    const Eigen::Vector3i side((scaled.x() - center.x() < 0.5) ? -1 : 1, (scaled.y() - center.y() < 0.5) ? -1 : 1,
                               (scaled.z() - center.z() < 0.5) ? -1 : 1);
    for (int dx = 0; dx <= 1; ++dx) {
      for (int dy = 0; dy <= 1; ++dy) {
        for (int dz = 0; dz <= 1; ++dz) visit(center + Eigen::Vector3i(dx * side.x(), dy * side.y(), dz * side.z()));
      }
    }
  }
  return found;
}

}  // namespace svr::colocation
