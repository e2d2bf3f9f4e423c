#pragma once

// 2-D collision footprints: oriented rectangles in the world's ground plane, for collision
// checks between vehicles (ego, scripted agents) and for distance / time-to-collision
// triggers of scenarios.

#include <array>

#include <Eigen/Core>

#include "svr/vehicle/bicycle.h"

namespace svr::vehicle {

/// An oriented rectangle in the world's x-y plane: centre, heading of its long (x) axis and
/// half extents. The rectangle is closed: its boundary belongs to it.
struct Footprint {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< m, in W
  double yaw = 0;                                     ///< rad, of the rectangle's x axis from W x
  double half_length = 0;                             ///< m, along the rectangle's x axis, >= 0
  double half_width = 0;                              ///< m, along its y axis, >= 0

  /// Unit x (length) and y (width) axes of the rectangle in W.
  Eigen::Vector2d AxisX() const;
  Eigen::Vector2d AxisY() const;

  /// The corners in W, counter-clockwise from front-left: front-left, rear-left, rear-right,
  /// front-right ("front" is +x).
  std::array<Eigen::Vector2d, 4> Corners() const;

  /// Whether p_world lies inside or on the boundary.
  bool Contains(const Eigen::Vector2d& p_world) const;

  /// The same rectangle grown by margin_m on every side (shrunk if negative, down to zero
  /// extent): a safety margin for triggers.
  Footprint Inflated(double margin_m) const;
};

/// The body box of a vehicle in `state`: centred footprint_center_offset_m ahead of the rear
/// axle along the heading, length_m x width_m.
Footprint FootprintOf(const VehicleState& state, const VehicleParams& params);

/// Whether the closed rectangles intersect, by the separating axis theorem (the four edge
/// normals of two rectangles are the only candidate axes). Touching counts as overlapping; for
/// rectangles that touch only within rounding (~1e-15 m at these sizes) either answer may come.
/// Precondition (not checked): finite fields, non-negative half extents.
bool Overlaps(const Footprint& a, const Footprint& b);

/// Shortest distance between the rectangles, m; 0 when they overlap. For disjoint convex
/// polygons the closest pair is a corner of one and an edge of the other, so this is the least
/// of the 32 corner-to-edge distances. Same precondition as Overlaps.
double Distance(const Footprint& a, const Footprint& b);

/// Shortest distance from p_world to the rectangle, m; 0 inside or on it.
double Distance(const Footprint& footprint, const Eigen::Vector2d& p_world);

}  // namespace svr::vehicle
