#pragma once

// Arc-length geometry of roads and lanes: what agents, the expert driver and the renderer
// need to follow a lane, place a stop line or paint a marking. All coordinates are in the
// world frame W of the road (metres); headings are rad about +z from +x.
//
// Offsets are perpendicular to the centreline, positive to its left. At a vertex, offset
// curves use a miter join (the offset point lies on the bisector of the two segment normals,
// at the offset distance from both segments), so a mitred offset of a valid road is again a
// simple polyline with the same number of vertices. World files are checked for this when
// they load (world_loader.h): corners tighter than a road's half width are rejected.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/world/world.h"

namespace svr::world {

/// Segments shorter than this have no reliable direction; polylines with one are rejected.
/// 1 mm is far below anything a track is built to and far above rounding in file coordinates.
inline constexpr double kMinSegmentLengthM = 1e-3;

/// A polyline may turn by at most this much at a vertex: a miter join of a sharper turn
/// reaches out to offset / cos(turn / 2), more than 3.9 times the offset, a spike no track has.
inline constexpr double kMaxTurnAngleDeg = 150;

/// Where a point lies relative to a LanePath.
struct PathProjection {
  double s_m = 0;        ///< arc length of the nearest point on the path
  double lateral_m = 0;  ///< signed distance to it, positive to the left of the path
};

/// A polyline with cumulative arc length, open or closed (the last point connects back to
/// the first). Immutable; copyable.
class LanePath {
 public:
  /// @throws std::invalid_argument if there are fewer than 2 points (3 if closed), a
  ///   coordinate is not finite, a segment (the closing one included) is shorter than
  ///   kMinSegmentLengthM, or the polyline turns by more than kMaxTurnAngleDeg at a vertex.
  LanePath(std::vector<Eigen::Vector2d> points, bool closed);

  /// Total length, m; for a closed path including the closing segment.
  double Length() const { return cumulative_m_.back(); }
  bool closed() const { return closed_; }
  /// The vertices as given (a closed path does not repeat the first point at the end).
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  /// Arc length at vertex i, 0 for the first vertex.
  double SAtVertex(std::size_t i) const { return cumulative_m_.at(i); }

  /// The point at arc length @p s_m. A closed path wraps s modulo Length(); an open path
  /// clamps s to [0, Length()].
  Eigen::Vector2d PointAt(double s_m) const;

  /// The heading of the segment that contains @p s_m (wrapped or clamped as in PointAt).
  /// Piecewise constant: at a vertex it is the heading of the segment that starts there.
  double HeadingAt(double s_m) const;

  /// The nearest point of the path to @p p_W: its arc length (in [0, Length()), or
  /// [0, Length()] when open) and the signed lateral distance, positive left. The sign
  /// comes from the segment the nearest point lies on (the first one on a tie).
  PathProjection Project(const Eigen::Vector2d& p_W) const;

 private:
  // Index of the segment holding s (already wrapped/clamped) and the s it starts at.
  std::size_t SegmentAt(double s_m) const;
  double Normalize(double s_m) const;
  Eigen::Vector2d SegmentEnd(std::size_t segment) const;

  std::vector<Eigen::Vector2d> points_;
  std::vector<double> cumulative_m_;  // points_.size() + 1 entries if closed, else size()
  bool closed_;
};

/// Checks that @p points make a valid path: at least 2 points (3 if closed), finite
/// coordinates, no segment (the closing one included) shorter than kMinSegmentLengthM, no
/// turn sharper than kMaxTurnAngleDeg. Points are numbered from 0 in messages.
/// @throws std::invalid_argument saying what is wrong and where ("segment 2 (point 2 to
///   point 3) is 0 m long ...").
void ValidatePolyline(const std::vector<Eigen::Vector2d>& points, bool closed);

/// The polyline offset by @p offset_m (positive to the left) with miter joins; open ends are
/// offset along their segment's normal. Same number of points as the input.
/// @throws std::invalid_argument if the input is not a valid LanePath polyline (see the
///   constructor), or if the offset folds back: an offset segment points against its
///   original (the corner is tighter than the offset). The message names the segment.
std::vector<Eigen::Vector2d> OffsetPolyline(const std::vector<Eigen::Vector2d>& points, bool closed,
                                            double offset_m);

/// The road's centreline as a path (s of stop lines is measured along it).
/// @throws std::invalid_argument if the centreline is not a valid polyline.
LanePath RoadCenterline(const Road& road);

/// The centreline offset by @p offset_m, positive to the left, direction of the centreline.
/// @throws std::invalid_argument as OffsetPolyline.
LanePath RoadOffsetPath(const Road& road, double offset_m);

/// Lateral offset of lane @p lane's centre from the road centreline, positive left:
/// (lane + 0.5 - lanes / 2) * lane_width. Lane 0 is the rightmost.
/// @throws std::out_of_range if lane is not in [0, road.lanes).
double LaneOffset(const Road& road, int lane);

/// Lateral offset of lane boundary @p boundary (0 = right edge, road.lanes = left edge).
/// @throws std::out_of_range if boundary is not in [0, road.lanes].
double LaneBoundaryOffset(const Road& road, int boundary);

/// The centre of lane @p lane, in the direction of the road's centreline (not necessarily
/// the direction of travel; see LaneTravelPath).
/// @throws std::out_of_range if lane is out of range; std::invalid_argument as OffsetPolyline.
LanePath LaneCenterline(const Road& road, int lane);

/// True if traffic in @p lane drives against the centreline direction: in right-hand
/// traffic, the lanes left of the centreline (LaneOffset > 0). With two lanes, lane 1.
/// @throws std::out_of_range if lane is out of range.
bool LaneRunsAgainstCenterline(const Road& road, int lane);

/// The centre of lane @p lane in its direction of travel: LaneCenterline, reversed if
/// LaneRunsAgainstCenterline. Arc length on it is then not the road's s.
/// @throws as LaneCenterline.
LanePath LaneTravelPath(const Road& road, int lane);

/// Length of the road's centreline, m (a closed road includes the closing segment).
/// @throws std::invalid_argument if the centreline is not a valid polyline.
double RoadLength(const Road& road);

/// Total paved width, lanes * lane_width, m.
double RoadWidth(const Road& road);

/// The centre line of a stop line's painted bar: across the lanes it covers (all lanes if
/// its list is empty; otherwise from the right edge of the lowest listed lane to the left edge
/// of the highest) at arc length s_m of the centreline, perpendicular to the segment there.
struct StopLineSegment {
  Eigen::Vector2d right_W = Eigen::Vector2d::Zero();  ///< end on the right of the centreline
  Eigen::Vector2d left_W = Eigen::Vector2d::Zero();
  double road_heading = 0;  ///< rad, centreline heading at s_m
};

/// @throws std::invalid_argument if @p stop_line is not on @p road or the road is invalid;
///   std::out_of_range if a listed lane is out of range.
StopLineSegment StopLineGeometry(const Road& road, const StopLine& stop_line);

}  // namespace svr::world
