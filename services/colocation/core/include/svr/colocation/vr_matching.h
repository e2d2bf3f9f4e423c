#pragma once

// The paper's VR matching error: the mean distance of virtual lidar points to their
// associated real planes (LOAM-style point-to-plane association), for a real scan and the
// virtual scan rendered for the same instant. Both clouds are taken as measured, in their
// own lidar frames: if the twin sat exactly where the robot is, the two lidars cast the same
// rays and the clouds coincide up to noise and the worlds' real differences.

#include <cstddef>
#include <vector>

#include "svr/geometry/lidar_point.h"

namespace svr::colocation {

struct VrMatchingOptions {
  int neighbours = 5;             ///< real points per plane fit
  double max_neighbour_m = 0.3;   ///< neighbours farther than this are not used
  double max_thickness_m = 0.05;  ///< thicker fits are not planes
  double max_distance_m = 0.5;    ///< farther virtual points have no real counterpart (e.g. virtual agents)
  double virtual_voxel_m = 0.05;  ///< virtual points are thinned to one per voxel first
};

struct VrMatchingError {
  std::size_t virtual_points = 0;  ///< after thinning
  std::size_t associated = 0;
  double mean_m = 0;
  double p95_m = 0;
};

/// @throws std::invalid_argument for options out of range (non-positive sizes, neighbours
///   outside [3, 8]).
VrMatchingError MeasureVrMatching(const std::vector<LidarPoint>& real_points,
                                  const std::vector<LidarPoint>& virtual_points,
                                  const VrMatchingOptions& options = {});

}  // namespace svr::colocation
