#pragma once

// The ego's route as one drivable path: the travel paths of the lanes of EgoSpec::route
// joined, between consecutive lanes on different roads, by a smooth connector through the
// intersection square where one lane runs in and the next runs out. The route knows its
// junctions (where the high-level command of conditional imitation learning, DESIGN.md "IL",
// is left / right / straight) and the stop lines it crosses with the lights that govern them,
// so an expert driver can follow it, stop for red and tell a learned policy what to do.
//
// Frames: everything is in the world frame W of the world the route was built on (x east,
// y north, metres; headings rad about +z from +x), as in svr/world/road_geometry.h.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/scenario/scenario.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world.h"

namespace svr::scenario {

/// The branch selector of conditional imitation learning. Values equal svr_msgs
/// DriveCommand_Constants::COMMAND_* so a node can cast without a table.
enum class HighLevelCommand : std::uint8_t {
  kFollowLane = 0,
  kLeft = 1,
  kRight = 2,
  kStraight = 3,
};

/// "follow_lane", "left", "right", "straight".
const char* ToString(HighLevelCommand command);

/// A turn of the route through an intersection square, or a pass straight through one.
struct Junction {
  std::string intersection;  ///< id of the world's Intersection
  HighLevelCommand kind = HighLevelCommand::kStraight;  ///< kLeft, kRight or kStraight
  /// Heading at s_end_m minus heading at s_begin_m, wrapped to (-pi, pi], rad; positive left.
  double heading_change_rad = 0;
  /// Where the manoeuvre begins: the earlier of the connector's start and the entry into the
  /// square, m along the route. CommandAt announces the junction from s_begin_m - announce.
  double s_begin_m = 0;
  /// Where it ends: the later of the connector's end and the exit from the square, m. On a
  /// closed route s_end_m may exceed Length() (the junction straddles s = 0).
  double s_end_m = 0;
  double s_enter_m = 0;  ///< where the path enters the square, m
  double s_exit_m = 0;   ///< where it leaves it, m (>= s_enter_m, may exceed Length() if closed)
  std::size_t from_lane = 0;  ///< index into Route::lanes() of the lane before the junction
  std::size_t to_lane = 0;    ///< index of the lane after it (== from_lane for a pass-through)
  world::Intersection square;  ///< a copy of the intersection's geometry
};

/// A stop line the route crosses in the direction of its lanes.
struct RouteStop {
  std::string stop_line;      ///< id of the world's StopLine
  std::string traffic_light;  ///< id of the TrafficLight governing it, "" if none
  double s_m = 0;             ///< where the route crosses the painted bar's centre line, m
};

/// Which stretch of the path follows which lane (connectors lie between stretches).
struct RouteLeg {
  world::LaneRef lane;
  double s_begin_m = 0;  ///< m along the route
  double s_end_m = 0;
};

/// Geometry choices of the connectors.
struct RouteConfig {
  /// A connector whose natural shape (tangent to both lanes, from the square's edge to the
  /// square's edge) would turn tighter than this starts earlier on the incoming lane and ends
  /// later on the outgoing one until it does not, m. 0.6 m leaves a LIMO (0.46 m at full lock,
  /// VehicleParams::MinTurningRadius) room for a pure-pursuit follower's transients, and is
  /// still tight enough for a right turn from the avenue's inner lane to stay on the paving.
  double min_turn_radius_m = 0.6;
  /// Connector sample spacing, m; 2 cm is 4 % of the tightest radius.
  double connector_spacing_m = 0.02;
  /// A heading change below this through a junction is "straight", rad (45 deg): more is a turn.
  double straight_threshold_rad = 0.7853981633974483;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// The ego's route. Immutable; copyable.
class Route {
 public:
  /// Builds the route through @p lanes (EgoSpec::route: the start lane first) on @p world.
  /// A route of one lane is that lane's travel path (closed for a loop); a route of several
  /// open lanes ends where the last lane ends, and a last lane on a closed road is followed
  /// for one lap.
  /// @param start where the ego starts (its lane must be lanes[0]); connectors are searched
  ///        ahead of it.
  /// @throws std::invalid_argument if lanes is empty, a road or lane does not exist, lanes[0]
  ///   is not start's lane, two consecutive lanes are on the same road, two consecutive lanes
  ///   do not both pass through an intersection square (ahead of where the route got onto the
  ///   first of them), or the turn between them is a U-turn (more than 150 deg); the message
  ///   names the lanes ("route lane 1 (main_ew lane 0) -> lane 2 (west_ns lane 1): ...").
  Route(const world::World& world, const std::vector<world::LaneRef>& lanes, const LanePosition& start,
        const RouteConfig& config = {});

  /// The drivable path: lane centres and connectors, in driving direction.
  const world::LanePath& path() const { return path_; }
  double Length() const { return path_.Length(); }
  bool closed() const { return path_.closed(); }
  /// Arc length of the ego's start position along path(), m.
  double start_s() const { return start_s_; }
  const std::vector<world::LaneRef>& lanes() const { return lanes_; }
  const std::vector<RouteLeg>& legs() const { return legs_; }
  /// Every intersection square the path passes through ahead of the start, in route order.
  const std::vector<Junction>& junctions() const { return junctions_; }
  /// Every stop line the path crosses in the direction of the lanes it covers, in route order.
  const std::vector<RouteStop>& stops() const { return stops_; }

  /// Nearest point of the whole path to @p p_W (see world::LanePath::Project).
  world::PathProjection Project(const Eigen::Vector2d& p_W) const;
  /// Nearest point of the path within [s_hint - behind_m, s_hint + ahead_m] (wrapped on a
  /// closed route, clamped on an open one): what a tracker uses so that a route passing near
  /// itself does not make it jump. The returned s is in [0, Length()).
  world::PathProjection ProjectNear(const Eigen::Vector2d& p_W, double s_hint_m, double behind_m,
                                    double ahead_m) const;

  /// The command to give at @p s_m: the kind of the junction whose
  /// [s_begin_m - announce_distance_m, s_end_m) holds s (wrapped on a closed route), else
  /// kFollowLane.
  HighLevelCommand CommandAt(double s_m, double announce_distance_m) const;
  /// The first junction whose s_end_m lies ahead of @p s_m (on a closed route, the next one
  /// round), nullptr if none.
  const Junction* NextJunction(double s_m) const;
  /// How far @p to_m lies ahead of @p from_m along the route, m: to - from on an open route;
  /// on a closed one wrapped into [-Length()/2, Length()/2).
  double Ahead(double from_m, double to_m) const;

  /// Largest path curvature (turn angle at a vertex over the mean of its two segments, 1/m)
  /// at vertices within [s0_m, s1_m] (s1 >= s0, wrapped on a closed route).
  double MaxCurvature(double s0_m, double s1_m) const;

 private:
  world::LanePath path_;
  double start_s_ = 0;
  std::vector<world::LaneRef> lanes_;
  std::vector<RouteLeg> legs_;
  std::vector<Junction> junctions_;
  std::vector<RouteStop> stops_;
  std::vector<double> vertex_curvature_;  // per path vertex, 1/m
};

/// A missed turn: the ego left a junction's square on another road than the route's next lane,
/// or on that road against its direction (a turn to the wrong side). Another lane of the same
/// road and direction is not a missed turn.
struct MissedTurn {
  double time_s = 0;
  std::string junction;     ///< intersection id
  world::LaneRef expected;  ///< the lane the route continues on
  std::string actual_road;  ///< the road the ego was on when it left the square ("" = none)
  int actual_lane = -1;     ///< its lane there (-1 = none)
};

struct RouteProgressConfig {
  /// The ego (rear-axle centre) is off the route while farther than this from the path, m.
  /// One lane width of the LIMO tracks (0.45 m): beyond it the ego is in another lane or off
  /// the road.
  double corridor_half_width_m = 0.45;
  /// Search window of the tracker behind / ahead of the last s, m. 2 m ahead is 2 s at the
  /// LIMO's top speed, far more than one update moves it.
  double window_behind_m = 0.5;
  double window_ahead_m = 2.0;
  /// The ego is on a lane if within this of its centre with its heading within
  /// lane_heading_tolerance_rad of the lane's, m (half a lane width: the nearer lane wins).
  double lane_match_m = 0.225;
  double lane_heading_tolerance_rad = 1.0471975511965976;  ///< 60 deg

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Follows the ego along a route over time: how far it progressed, whether it is inside the
/// route's corridor, and which turns it missed. Keeps a reference to the world (lane lookup
/// for missed turns): the world must outlive it. Deterministic.
class RouteProgress {
 public:
  /// @throws std::invalid_argument if config.Validate() does.
  RouteProgress(const world::World& world, Route route, const RouteProgressConfig& config = {});

  /// Feeds the ego's rear-axle pose at time @p t_s (times non-decreasing).
  void Update(double t_s, const Eigen::Vector2d& p_W, double yaw);
  /// The ego was carried (an evaluation's put-back) to route arc length @p s_m, at most one
  /// route length ahead: tracking goes on from there (Update's search window would not find
  /// it), the junctions jumped over are neither passed nor missed, and the distance jumped
  /// does not count as progress. @throws std::invalid_argument for a non-finite @p s_m.
  void Relocate(double s_m);

  const Route& route() const { return route_; }
  /// Current arc length along the route, unwrapped on a closed route (grows past Length()
  /// lap after lap), m.
  double s() const { return s_unwrapped_; }
  /// Largest distance driven along the route so far (s() - start_s() less what Relocate
  /// carried the ego), m.
  double progress_m() const { return progress_m_; }
  /// Signed distance to the path at the last update, m (positive left).
  double lateral_m() const { return lateral_m_; }
  /// Whether the ego is outside the corridor now.
  bool off_route() const { return off_route_; }
  /// How many times the ego left the corridor (each excursion once).
  int corridor_exits() const { return corridor_exits_; }
  const std::vector<MissedTurn>& missed_turns() const { return missed_; }
  /// Junctions the ego has passed (each evaluated once), in order.
  std::size_t junctions_passed() const { return junctions_passed_; }
  /// On an open route: the ego reached the last 5 cm of the path.
  bool reached_end() const { return reached_end_; }

 private:
  void EvaluateJunction(double t_s, const Eigen::Vector2d& p_W, double yaw);

  const world::World& world_;
  Route route_;
  RouteProgressConfig config_;
  bool started_ = false;
  double s_local_ = 0;
  double s_unwrapped_ = 0;
  double progress_m_ = 0;
  double jumped_m_ = 0;  // s carried by Relocate (and moved off the corridor before it), not driven
  double lateral_m_ = 0;
  bool off_route_ = false;
  int corridor_exits_ = 0;
  std::vector<MissedTurn> missed_;
  std::size_t next_junction_ = 0;  // index into route_.junctions() of the one to evaluate next
  bool inside_square_ = false;
  std::size_t junctions_passed_ = 0;
  bool reached_end_ = false;
};

/// The lane whose centre @p p_W is nearest to, among lanes whose travel heading is within
/// @p heading_tolerance_rad of @p yaw and whose centre is within @p max_distance_m; false if
/// none. (Used for missed turns; exposed for tests and monitors.)
bool FindLane(const world::World& world, const Eigen::Vector2d& p_W, double yaw, double max_distance_m,
              double heading_tolerance_rad, world::LaneRef* lane);

/// How far @p p_W lies outside the square of @p intersection, m (negative inside).
double OutsideSquare(const world::Intersection& intersection, const Eigen::Vector2d& p_W);

}  // namespace svr::scenario
