#include "svr/colocation/vr_matching.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "svr/colocation/voxel_map.h"

namespace svr::colocation {

namespace {

std::vector<Eigen::Vector3d> FinitePositions(const std::vector<LidarPoint>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const LidarPoint& p : points) {
    const Eigen::Vector3d v = p.position.cast<double>();
    if (v.allFinite()) out.push_back(v);
  }
  return out;
}

}  // namespace

VrMatchingError MeasureVrMatching(const std::vector<LidarPoint>& real_points,
                                  const std::vector<LidarPoint>& virtual_points, const VrMatchingOptions& options) {
  if (options.neighbours < 3 || options.neighbours > VoxelHashMap::kMaxNeighbours || !(options.max_neighbour_m > 0) ||
      !(options.max_thickness_m > 0) || !(options.max_distance_m > 0) || !(options.virtual_voxel_m > 0)) {
    throw std::invalid_argument("MeasureVrMatching: options out of range (sizes must be > 0, neighbours in [3, 8])");
  }
  VoxelHashMap real_map(options.max_neighbour_m, 64);
  real_map.Insert(FinitePositions(real_points));
  const std::vector<Eigen::Vector3d> virtual_thinned = VoxelDownsample(FinitePositions(virtual_points), options.virtual_voxel_m);

  VrMatchingError error;
  error.virtual_points = virtual_thinned.size();
  std::vector<double> distances;
  distances.reserve(virtual_thinned.size());
  VoxelHashMap::Neighbours neighbours;
  for (const Eigen::Vector3d& p : virtual_thinned) {
    const int found = real_map.Nearest(p, options.neighbours, options.max_neighbour_m, neighbours);
    if (found < options.neighbours) continue;
    const std::optional<Plane> plane = FitPlane(neighbours.data(), found, options.max_thickness_m);
    if (!plane) continue;
    const double d = std::abs(plane->SignedDistance(p));
    if (d > options.max_distance_m) continue;
    distances.push_back(d);
  }
  error.associated = distances.size();
  if (distances.empty()) return error;
  double sum = 0;
  for (double d : distances) sum += d;
  error.mean_m = sum / static_cast<double>(distances.size());
  const std::size_t k = std::min(distances.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(distances.size())));
  std::nth_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(k), distances.end());
  error.p95_m = distances[k];
  return error;
}

}  // namespace svr::colocation
