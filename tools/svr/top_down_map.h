// A top-down picture of a world: roads, markings, objects, lights (coloured by their state),
// optional lidar points and agent footprints. For people, not for algorithms.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "svr/geometry/lidar_point.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/world.h"

namespace svr::cli {

/// A polyline in the world frame with its own colour (BGR) and stroke width.
struct MapPath {
  std::vector<Eigen::Vector2d> points;
  cv::Scalar bgr;
  double width_m = 0.02;
};

struct MapOverlay {
  std::vector<vehicle::Footprint> agents;       ///< drawn red
  std::vector<vehicle::Footprint> egos;         ///< drawn blue
  std::vector<Eigen::Vector2d> trajectory;      ///< ego path so far, drawn blue
  std::vector<MapPath> paths;                   ///< drawn in order, after the trajectory, under the footprints
  std::vector<LidarPoint> scan;                 ///< in the lidar frame
  Eigen::Isometry3d X_world_lidar = Eigen::Isometry3d::Identity();
  double time_s = 0;                            ///< for traffic-light states
  std::string caption;
};

/// Renders @p world from above at @p pixels_per_metre (the whole ground square).
cv::Mat DrawTopDown(const world::World& world, const MapOverlay& overlay, double pixels_per_metre = 40);

/// The part of a DrawTopDown image showing the rectangle of @p width_m x @p height_m centred
/// at @p center_W (clipped to the image).
cv::Mat CropTopDown(const cv::Mat& map, const world::World& world, const Eigen::Vector2d& center_W, double width_m,
                    double height_m, double pixels_per_metre = 40);

/// The axis-aligned box (min, max corners) around every road, wall and object, plus @p margin_m.
std::pair<Eigen::Vector2d, Eigen::Vector2d> ContentBounds(const world::World& world, double margin_m = 0.5);

}  // namespace svr::cli
