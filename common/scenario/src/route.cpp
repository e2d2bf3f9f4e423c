#include "svr/scenario/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace svr::scenario {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Consecutive path points closer than this are merged: above world::kMinSegmentLengthM (1 mm)
// so the path is always a valid LanePath, far below the 2 cm connector spacing.
constexpr double kMergeDistanceM = 2e-3;
// The largest turn a connector may make: a sharper one is a U-turn, which no junction of a
// LIMO track has room for (and which LanePath would reject at a vertex anyway).
constexpr double kMaxConnectorTurnRad = 150.0 * kPi / 180.0;
// A connector never starts closer than this to where the route got onto its lane, nor ends
// closer than this to an open lane's end, m.
constexpr double kLegMarginM = 0.05;
// Behind the start on a closed first lane of a multi-lane route, the path begins this far back,
// so a tracker starting at the start has path behind it, m.
constexpr double kBackMarginM = 0.5;

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string LaneName(const world::LaneRef& lane) { return lane.road + " lane " + std::to_string(lane.lane); }

double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

Eigen::Vector2d Direction(double heading) { return {std::cos(heading), std::sin(heading)}; }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The point p in the square's frame (origin at its centre, axes along its sides).
Eigen::Vector2d InSquareFrame(const world::Intersection& square, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d d = p_W - square.center;
  const double c = std::cos(square.yaw);
  const double s = std::sin(square.yaw);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

// Number of segments of a path (the closing one included).
std::size_t SegmentCount(const world::LanePath& path) {
  return path.closed() ? path.points().size() : path.points().size() - 1;
}

Eigen::Vector2d SegmentEnd(const world::LanePath& path, std::size_t k) {
  return path.points()[(k + 1) % path.points().size()];
}

// The s intervals over which `path` lies inside `square` (Liang-Barsky clipping of every
// segment), merged where they touch. On a closed path an interval through s = 0 is returned
// once, as [begin, Length() + end).
std::vector<std::pair<double, double>> SquareIntervals(const world::LanePath& path, const world::Intersection& square) {
  const double h = square.size_m / 2;
  std::vector<std::pair<double, double>> parts;
  for (std::size_t k = 0; k < SegmentCount(path); ++k) {
    const Eigen::Vector2d a = InSquareFrame(square, path.points()[k]);
    const Eigen::Vector2d b = InSquareFrame(square, SegmentEnd(path, k));
    const Eigen::Vector2d d = b - a;
    double t0 = 0;
    double t1 = 1;
    bool outside = false;
    for (int axis = 0; axis < 2 && !outside; ++axis) {
      for (const double sign : {-1.0, 1.0}) {
        // Inside: sign * (a + t d)[axis] <= h.
        const double p = sign * d[axis];
        const double q = h - sign * a[axis];
        if (p == 0) {
          if (q < 0) outside = true;
        } else {
          const double t = q / p;
          if (p < 0) {
            t0 = std::max(t0, t);
          } else {
            t1 = std::min(t1, t);
          }
        }
      }
    }
    if (outside || t0 >= t1) continue;
    const double s0 = path.SAtVertex(k);
    const double length = (SegmentEnd(path, k) - path.points()[k]).norm();
    parts.emplace_back(s0 + t0 * length, s0 + t1 * length);
  }
  std::vector<std::pair<double, double>> merged;
  for (const auto& part : parts) {
    if (!merged.empty() && part.first <= merged.back().second + 1e-9) {
      merged.back().second = std::max(merged.back().second, part.second);
    } else {
      merged.push_back(part);
    }
  }
  if (path.closed() && merged.size() >= 2 && merged.front().first <= 1e-9 &&
      merged.back().second >= path.Length() - 1e-9) {
    merged.back().second = path.Length() + merged.front().second;
    merged.erase(merged.begin());
  }
  return merged;
}

// Appends p unless it is within kMergeDistanceM of the last point.
void Append(std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& p) {
  if (points.empty() || (points.back() - p).norm() >= kMergeDistanceM) points.push_back(p);
}

// The polyline of `lane` from s0 to s1 (s1 >= s0; wrapped on a closed lane, clamped on an open one).
void AppendSubPath(std::vector<Eigen::Vector2d>& points, const world::LanePath& lane, double s0, double s1) {
  Append(points, lane.PointAt(s0));
  const double length = lane.Length();
  const std::size_t n = lane.points().size();
  const int laps = lane.closed() ? 3 : 1;
  for (int m = 0; m < laps; ++m) {
    for (std::size_t i = 0; i < n; ++i) {
      const double s = lane.SAtVertex(i) + m * length;
      if (s > s0 && s < s1) Append(points, lane.points()[i]);
    }
  }
  Append(points, lane.PointAt(s1));
}

Eigen::Vector2d Bezier(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2,
                       const Eigen::Vector2d& p3, double t) {
  const double u = 1 - t;
  return u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3;
}

// Cumulative length of the polyline `points` (closed or not) up to the end.
double PolylineLength(const std::vector<Eigen::Vector2d>& points) {
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

// Where a connector between two lanes runs: the lanes' arc lengths at its ends and its
// Bezier control points.
struct Connector {
  double s_from = 0;  // on the incoming lane
  double s_to = 0;    // on the outgoing lane
  Eigen::Vector2d p0, p1, p2, p3;
};

// The connector from `from` (leaving it at or after s_in) to `to` (joining it at or before
// s_out): a cubic Bezier tangent to both lanes. With turn angle theta and the distances a, b
// from its ends to the corner where the two tangents meet, the handles are
// k * a and k * b with k = (4/3) tan(theta/4) / tan(theta/2), which is the classic circular-arc
// approximation when a == b (a circle of radius a / tan(theta/2)). If that circle (or, for
// a != b, the ellipse-like curve with end radii ~a^2/b and b^2/a) is tighter than
// min_radius, the ends move back along `from` and forward along `to` until it is not.
Connector MakeConnector(const world::LanePath& from, double s_in, double s_from_min, const world::LanePath& to,
                        double s_out, double s_to_max, double min_radius, const std::string& what) {
  Connector c;
  double s0 = s_in;
  double s3 = s_out;
  for (int iteration = 0; iteration < 6; ++iteration) {
    c.p0 = from.PointAt(s0);
    c.p3 = to.PointAt(s3);
    const double h0 = from.HeadingAt(s0);
    const double h3 = to.HeadingAt(s3);
    const Eigen::Vector2d d0 = Direction(h0);
    const Eigen::Vector2d d3 = Direction(h3);
    const double theta = WrapAngle(h3 - h0);
    if (std::abs(theta) > kMaxConnectorTurnRad) {
      throw std::invalid_argument(what + ": the turn is " + Number(std::round(std::abs(theta) * 180 / kPi)) +
                                  " deg, a U-turn (at most 150 deg)");
    }
    const double chord = (c.p3 - c.p0).norm();
    const double denominator = Cross(d0, d3);
    double a = chord / 3;
    double b = chord / 3;
    double k = 1;
    bool turning = std::abs(theta) > 1e-3 && std::abs(denominator) > 1e-9;
    if (turning) {
      // p0 + a d0 = p3 - b d3: the corner where the tangents meet.
      const Eigen::Vector2d r = c.p3 - c.p0;
      a = Cross(r, d3) / denominator;
      b = Cross(d0, r) / denominator;
      turning = a > 0 && b > 0;
      if (!turning) a = b = chord / 3;
    }
    if (turning) {
      const double half = std::abs(theta) / 2;
      k = (4.0 / 3.0) * std::tan(half / 2) / std::tan(half);
      // Tangent length of a circle of radius min_radius turning by theta.
      const double needed = min_radius * std::tan(half);
      double a_needed = std::max(a, needed);
      double b_needed = std::max(b, needed);
      if (a_needed * a_needed / b_needed < needed) a_needed = std::sqrt(needed * b_needed);
      if (b_needed * b_needed / a_needed < needed) b_needed = std::sqrt(needed * a_needed);
      const double move_back = a_needed - a;
      const double move_on = b_needed - b;
      const double new_s0 = std::max(s_from_min, s0 - move_back);
      const double new_s3 = std::min(s_to_max, s3 + move_on);
      if (std::abs(new_s0 - s0) > 1e-6 || std::abs(new_s3 - s3) > 1e-6) {
        s0 = new_s0;
        s3 = new_s3;
        continue;
      }
    }
    c.p1 = c.p0 + k * a * d0;
    c.p2 = c.p3 - k * b * d3;
    c.s_from = s0;
    c.s_to = s3;
    return c;
  }
  // The lanes curve where the connector moves to; settle for the last shape.
  const Eigen::Vector2d d0 = Direction(from.HeadingAt(s0));
  const Eigen::Vector2d d3 = Direction(to.HeadingAt(s3));
  const double chord = (c.p3 - c.p0).norm();
  c.p1 = c.p0 + chord / 3 * d0;
  c.p2 = c.p3 - chord / 3 * d3;
  c.s_from = s0;
  c.s_to = s3;
  return c;
}

}  // namespace

const char* ToString(HighLevelCommand command) {
  switch (command) {
    case HighLevelCommand::kFollowLane:
      return "follow_lane";
    case HighLevelCommand::kLeft:
      return "left";
    case HighLevelCommand::kRight:
      return "right";
    case HighLevelCommand::kStraight:
      return "straight";
  }
  return "unknown";
}

double OutsideSquare(const world::Intersection& intersection, const Eigen::Vector2d& p_W) {
  return InSquareFrame(intersection, p_W).cwiseAbs().maxCoeff() - intersection.size_m / 2;
}

void RouteConfig::Validate() const {
  if (!(min_turn_radius_m > 0) || !std::isfinite(min_turn_radius_m)) {
    throw std::invalid_argument("RouteConfig.min_turn_radius_m must be > 0, got " + Number(min_turn_radius_m));
  }
  if (!(connector_spacing_m >= 0.002 && connector_spacing_m <= 0.5)) {
    throw std::invalid_argument("RouteConfig.connector_spacing_m must be in [0.002, 0.5], got " +
                                Number(connector_spacing_m));
  }
  if (!(straight_threshold_rad > 0 && straight_threshold_rad < kPi)) {
    throw std::invalid_argument("RouteConfig.straight_threshold_rad must be in (0, pi), got " +
                                Number(straight_threshold_rad));
  }
}

namespace {

struct BuiltPath {
  std::vector<Eigen::Vector2d> points;
  bool closed = false;
  double start_s = 0;
  std::vector<RouteLeg> legs;
  struct Span {
    double s_begin = 0;
    double s_end = 0;
    std::size_t from = 0;
    std::size_t to = 0;
  };
  std::vector<Span> connectors;
};

BuiltPath BuildPath(const world::World& world, const std::vector<world::LaneRef>& lanes,
                    const std::vector<world::LanePath>& paths, const LanePosition& start, const RouteConfig& config) {
  BuiltPath out;
  const world::LanePath& first = paths.front();
  if (lanes.size() == 1) {
    out.points = first.points();
    out.closed = first.closed();
    out.start_s = first.closed() ? std::fmod(start.s_m, first.Length()) : std::clamp(start.s_m, 0.0, first.Length());
    out.legs.push_back({lanes.front(), 0, first.Length()});
    return out;
  }
  // Where the current leg begins on its lane, and where the route got onto it (searches for
  // the next junction start there). Unwrapped on closed lanes.
  double leg_begin = 0;
  double s_current = start.s_m;
  if (first.closed()) {
    s_current = std::fmod(start.s_m, first.Length());
    const double back = std::min(kBackMarginM, first.Length() / 4);
    leg_begin = s_current - back;
    out.start_s = back;
  } else {
    s_current = std::clamp(start.s_m, 0.0, first.Length());
    out.start_s = s_current;
  }
  for (std::size_t i = 0; i + 1 < lanes.size(); ++i) {
    const world::LanePath& from = paths[i];
    const world::LanePath& to = paths[i + 1];
    const std::string what = "route lane " + std::to_string(i) + " (" + LaneName(lanes[i]) + ") -> lane " +
                             std::to_string(i + 1) + " (" + LaneName(lanes[i + 1]) + ")";
    // The first square ahead on `from` that `to` also passes through.
    const world::Intersection* best = nullptr;
    double best_in = std::numeric_limits<double>::infinity();
    double best_out = 0;
    for (const world::Intersection& square : world.intersections) {
      const auto to_intervals = SquareIntervals(to, square);
      if (to_intervals.empty()) continue;
      for (const auto& [enter, exit] : SquareIntervals(from, square)) {
        double e = enter;
        double x = exit;
        if (from.closed()) {
          while (x <= s_current) {
            e += from.Length();
            x += from.Length();
          }
        }
        if (x <= s_current || e < s_current - 1e-9) continue;  // behind, or the route is in it
        if (e < best_in) {
          best_in = e;
          best = &square;
          best_out = std::min(to_intervals.front().second, to.Length() - (to.closed() ? 0.0 : kLegMarginM));
        }
      }
    }
    if (best == nullptr) {
      throw std::invalid_argument(what + ": not connected through an intersection (no intersection square lies on "
                                         "both lanes' travel paths ahead of s = " +
                                  Number(s_current) + " m on " + LaneName(lanes[i]) + ")");
    }
    const double s_from_min = std::max(s_current, leg_begin) + kLegMarginM;
    const double s_to_max = to.closed() ? best_out + to.Length() / 4 : to.Length() - kLegMarginM;
    const Connector c =
        MakeConnector(from, std::max(best_in, s_from_min), s_from_min, to, best_out, s_to_max,
                      config.min_turn_radius_m, what + " through " + best->id);
    AppendSubPath(out.points, from, leg_begin, c.s_from);
    const double leg_end_s = PolylineLength(out.points);
    const double approx = (c.p1 - c.p0).norm() + (c.p2 - c.p1).norm() + (c.p3 - c.p2).norm();
    const int samples = std::max(8, static_cast<int>(std::ceil(approx / config.connector_spacing_m)));
    for (int j = 1; j <= samples; ++j) Append(out.points, Bezier(c.p0, c.p1, c.p2, c.p3, static_cast<double>(j) / samples));
    out.connectors.push_back({leg_end_s, PolylineLength(out.points), i, i + 1});
    leg_begin = c.s_to;
    s_current = c.s_to;
    if (i + 2 == lanes.size()) {
      const double end = to.closed() ? leg_begin + to.Length() - kLegMarginM : to.Length();
      AppendSubPath(out.points, to, leg_begin, end);
    }
  }
  // Leg k runs from where connector k - 1 ends to where connector k begins.
  std::vector<RouteLeg> legs;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    RouteLeg leg;
    leg.lane = lanes[i];
    leg.s_begin_m = i == 0 ? 0.0 : out.connectors[i - 1].s_end;
    leg.s_end_m = i + 1 < lanes.size() ? out.connectors[i].s_begin : PolylineLength(out.points);
    legs.push_back(leg);
  }
  out.legs = legs;
  return out;
}

}  // namespace

Route::Route(const world::World& world, const std::vector<world::LaneRef>& lanes, const LanePosition& start,
             const RouteConfig& config)
    : path_({{0, 0}, {1, 0}}, false), lanes_(lanes) {
  config.Validate();
  if (lanes.empty()) throw std::invalid_argument("route: no lanes (the route lists at least the start lane)");
  if (lanes.front().road != start.lane.road || lanes.front().lane != start.lane.lane) {
    throw std::invalid_argument("route: lane 0 (" + LaneName(lanes.front()) + ") is not the start lane (" +
                                LaneName(start.lane) + ")");
  }
  std::vector<world::LanePath> paths;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const world::Road* road = world.FindRoad(lanes[i].road);
    if (road == nullptr) {
      throw std::invalid_argument("route lane " + std::to_string(i) + ": no road '" + lanes[i].road + "' in world '" +
                                  world.name + "'");
    }
    if (lanes[i].lane < 0 || lanes[i].lane >= road->lanes) {
      throw std::invalid_argument("route lane " + std::to_string(i) + ": road '" + road->id + "' has lanes 0.." +
                                  std::to_string(road->lanes - 1) + ", not lane " + std::to_string(lanes[i].lane));
    }
    if (i > 0 && lanes[i].road == lanes[i - 1].road) {
      throw std::invalid_argument("route lane " + std::to_string(i - 1) + " (" + LaneName(lanes[i - 1]) + ") -> lane " +
                                  std::to_string(i) + " (" + LaneName(lanes[i]) +
                                  "): consecutive lanes on the same road (a route changes roads only at "
                                  "intersections; lane changes are not part of a route)");
    }
    paths.push_back(world::LaneTravelPath(*road, lanes[i].lane));
  }

  BuiltPath built = BuildPath(world, lanes, paths, start, config);
  path_ = world::LanePath(std::move(built.points), built.closed);
  start_s_ = built.start_s;
  legs_ = std::move(built.legs);
  const double length = path_.Length();

  // Curvature at every vertex.
  const auto& points = path_.points();
  const std::size_t n = points.size();
  vertex_curvature_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!path_.closed() && (i == 0 || i + 1 == n)) continue;
    const Eigen::Vector2d& previous = points[(i + n - 1) % n];
    const Eigen::Vector2d& next = points[(i + 1) % n];
    const Eigen::Vector2d in = points[i] - previous;
    const Eigen::Vector2d out = next - points[i];
    const double turn = std::atan2(Cross(in, out), in.dot(out));
    vertex_curvature_[i] = std::abs(turn) / ((in.norm() + out.norm()) / 2);
  }

  // Junctions: every pass through a square, matched with the connector inside it.
  for (const world::Intersection& square : world.intersections) {
    for (const auto& [enter, exit] : SquareIntervals(path_, square)) {
      if (!path_.closed() && (exit <= start_s_ || exit >= length - 1e-6)) continue;
      Junction junction;
      junction.intersection = square.id;
      junction.square = square;
      junction.s_enter_m = enter;
      junction.s_exit_m = exit;
      junction.s_begin_m = enter;
      junction.s_end_m = exit;
      bool matched = false;
      for (const BuiltPath::Span& span : built.connectors) {
        if (span.s_end >= enter && span.s_begin <= exit) {
          junction.s_begin_m = std::min(enter, span.s_begin);
          junction.s_end_m = std::max(exit, span.s_end);
          junction.from_lane = span.from;
          junction.to_lane = span.to;
          matched = true;
          break;
        }
      }
      if (!matched) {
        std::size_t leg = 0;
        const double s = std::fmod(enter, length);
        for (std::size_t k = 0; k < legs_.size(); ++k) {
          if (s >= legs_[k].s_begin_m - 1e-9) leg = k;
        }
        junction.from_lane = leg;
        junction.to_lane = leg;
      }
      // Heading of the segment ending at s_begin_m (the incoming lane) to that of the segment
      // starting at s_end_m (the outgoing lane); HeadingAt gives the segment starting at s.
      const double before = path_.closed() ? junction.s_begin_m - 1e-6 : std::max(0.0, junction.s_begin_m - 1e-6);
      junction.heading_change_rad = WrapAngle(path_.HeadingAt(junction.s_end_m) - path_.HeadingAt(before));
      if (std::abs(junction.heading_change_rad) < config.straight_threshold_rad) {
        junction.kind = HighLevelCommand::kStraight;
      } else {
        junction.kind = junction.heading_change_rad > 0 ? HighLevelCommand::kLeft : HighLevelCommand::kRight;
      }
      junctions_.push_back(junction);
    }
  }
  std::sort(junctions_.begin(), junctions_.end(),
            [](const Junction& a, const Junction& b) { return a.s_begin_m < b.s_begin_m; });

  // Stop lines the path crosses in the direction of the lane under it.
  for (const world::StopLine& stop_line : world.stop_lines) {
    const world::Road* road = world.FindRoad(stop_line.road);
    if (road == nullptr) continue;
    const world::StopLineSegment bar = world::StopLineGeometry(*road, stop_line);
    const Eigen::Vector2d bar_d = bar.left_W - bar.right_W;
    const Eigen::Vector2d normal = bar_d.normalized();  // left of the road's centreline
    const Eigen::Vector2d center = world::RoadCenterline(*road).PointAt(stop_line.s_m);
    for (std::size_t k = 0; k < SegmentCount(path_); ++k) {
      const Eigen::Vector2d a = points[k];
      const Eigen::Vector2d d = SegmentEnd(path_, k) - a;
      const double denominator = Cross(d, bar_d);
      if (std::abs(denominator) < 1e-12) continue;
      const Eigen::Vector2d r = bar.right_W - a;
      const double t = Cross(r, bar_d) / denominator;  // along the path segment
      const double u = Cross(r, d) / denominator;      // along the bar
      if (t < 0 || t >= 1 || u < 0 || u > 1) continue;
      const Eigen::Vector2d crossing = a + t * d;
      const double offset = (crossing - center).dot(normal);
      const int lane = std::clamp(static_cast<int>(std::floor(offset / road->lane_width_m + road->lanes / 2.0)), 0,
                                  road->lanes - 1);
      if (!stop_line.lanes.empty() &&
          std::find(stop_line.lanes.begin(), stop_line.lanes.end(), lane) == stop_line.lanes.end()) {
        continue;
      }
      Eigen::Vector2d travel = Direction(bar.road_heading);
      if (world::LaneRunsAgainstCenterline(*road, lane)) travel = -travel;
      if (d.dot(travel) <= 0) continue;
      RouteStop stop;
      stop.stop_line = stop_line.id;
      stop.s_m = path_.SAtVertex(k) + t * d.norm();
      for (const world::TrafficLight& light : world.traffic_lights) {
        if (light.stop_line == stop_line.id) {
          stop.traffic_light = light.id;
          break;
        }
      }
      stops_.push_back(stop);
    }
  }
  std::sort(stops_.begin(), stops_.end(), [](const RouteStop& a, const RouteStop& b) { return a.s_m < b.s_m; });
}

world::PathProjection Route::Project(const Eigen::Vector2d& p_W) const { return path_.Project(p_W); }

world::PathProjection Route::ProjectNear(const Eigen::Vector2d& p_W, double s_hint_m, double behind_m,
                                         double ahead_m) const {
  const double length = path_.Length();
  double lo = s_hint_m - behind_m;
  double hi = s_hint_m + ahead_m;
  if (!path_.closed()) {
    lo = std::max(lo, 0.0);
    hi = std::min(hi, length);
    if (hi < lo) hi = lo;
  } else if (hi - lo >= length) {
    return path_.Project(p_W);
  }
  world::PathProjection best;
  double best_distance = std::numeric_limits<double>::infinity();
  const auto& points = path_.points();
  const int laps = path_.closed() ? 1 : 0;
  for (int m = -laps; m <= laps + (path_.closed() ? 1 : 0); ++m) {
    for (std::size_t k = 0; k < SegmentCount(path_); ++k) {
      const double s0 = path_.SAtVertex(k) + m * length;
      const double s1 = path_.SAtVertex(k + 1) + m * length;
      if (s1 < lo || s0 > hi) continue;
      const Eigen::Vector2d a = points[k];
      const Eigen::Vector2d d = SegmentEnd(path_, k) - a;
      const double segment = s1 - s0;
      double t = std::clamp((p_W - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      t = std::clamp(t, (lo - s0) / segment, (hi - s0) / segment);
      t = std::clamp(t, 0.0, 1.0);
      const Eigen::Vector2d nearest = a + t * d;
      const double distance = (p_W - nearest).norm();
      if (distance < best_distance) {
        best_distance = distance;
        best.s_m = s0 + t * segment;
        best.lateral_m = Cross(d, p_W - a) >= 0 ? distance : -distance;
      }
    }
  }
  if (path_.closed()) {
    best.s_m = std::fmod(best.s_m, length);
    if (best.s_m < 0) best.s_m += length;
  }
  return best;
}

double Route::Ahead(double from_m, double to_m) const {
  double d = to_m - from_m;
  if (!path_.closed()) return d;
  const double length = path_.Length();
  d = std::fmod(d + length / 2, length);
  if (d < 0) d += length;
  return d - length / 2;
}

HighLevelCommand Route::CommandAt(double s_m, double announce_distance_m) const {
  const double length = path_.Length();
  for (const Junction& junction : junctions_) {
    const double lo = junction.s_begin_m - announce_distance_m;
    const double hi = junction.s_end_m;
    if (path_.closed()) {
      double d = std::fmod(s_m - lo, length);
      if (d < 0) d += length;
      if (d < hi - lo) return junction.kind;
    } else if (s_m >= lo && s_m < hi) {
      return junction.kind;
    }
  }
  return HighLevelCommand::kFollowLane;
}

const Junction* Route::NextJunction(double s_m) const {
  const Junction* best = nullptr;
  double best_ahead = std::numeric_limits<double>::infinity();
  for (const Junction& junction : junctions_) {
    double ahead = junction.s_end_m - s_m;
    if (path_.closed()) {
      ahead = std::fmod(ahead, path_.Length());
      if (ahead <= 0) ahead += path_.Length();
    }
    if (ahead > 0 && ahead < best_ahead) {
      best_ahead = ahead;
      best = &junction;
    }
  }
  return best;
}

double Route::MaxCurvature(double s0_m, double s1_m) const {
  double best = 0;
  const double length = path_.Length();
  const std::size_t n = path_.points().size();
  for (int m = path_.closed() ? -1 : 0; m <= (path_.closed() ? 2 : 0); ++m) {
    for (std::size_t i = 0; i < n; ++i) {
      const double s = path_.SAtVertex(i) + m * length;
      if (s >= s0_m && s <= s1_m) best = std::max(best, vertex_curvature_[i]);
    }
  }
  return best;
}

// --- RouteProgress -------------------------------------------------------------------------

void RouteProgressConfig::Validate() const {
  const auto positive = [](double value, const char* name) {
    if (!(value > 0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("RouteProgressConfig.") + name + " must be > 0, got " + Number(value));
    }
  };
  positive(corridor_half_width_m, "corridor_half_width_m");
  positive(window_behind_m, "window_behind_m");
  positive(window_ahead_m, "window_ahead_m");
  positive(lane_match_m, "lane_match_m");
  if (!(lane_heading_tolerance_rad > 0 && lane_heading_tolerance_rad < kPi)) {
    throw std::invalid_argument("RouteProgressConfig.lane_heading_tolerance_rad must be in (0, pi), got " +
                                Number(lane_heading_tolerance_rad));
  }
}

bool FindLane(const world::World& world, const Eigen::Vector2d& p_W, double yaw, double max_distance_m,
              double heading_tolerance_rad, world::LaneRef* lane) {
  double best = std::numeric_limits<double>::infinity();
  for (const world::Road& road : world.roads) {
    for (int k = 0; k < road.lanes; ++k) {
      const world::LanePath path = world::LaneTravelPath(road, k);
      const world::PathProjection on = path.Project(p_W);
      if (std::abs(on.lateral_m) > max_distance_m || std::abs(on.lateral_m) >= best) continue;
      // Beyond an open lane's ends the projection clamps: not on it.
      if (!path.closed() && (on.s_m <= 0 || on.s_m >= path.Length()) && std::abs(on.lateral_m) > 1e-6) continue;
      if (std::abs(WrapAngle(path.HeadingAt(on.s_m) - yaw)) > heading_tolerance_rad) continue;
      best = std::abs(on.lateral_m);
      if (lane != nullptr) *lane = {road.id, k};
    }
  }
  return std::isfinite(best);
}

RouteProgress::RouteProgress(const world::World& world, Route route, const RouteProgressConfig& config)
    : world_(world), route_(std::move(route)), config_(config) {
  config_.Validate();
  s_local_ = route_.start_s();
  s_unwrapped_ = s_local_;
  // The first junction still ahead of the start.
  const auto& junctions = route_.junctions();
  next_junction_ = junctions.size();
  for (std::size_t i = 0; i < junctions.size(); ++i) {
    if (route_.closed() ? route_.Ahead(s_local_, junctions[i].s_end_m) > 0 : junctions[i].s_end_m > s_local_) {
      next_junction_ = i;
      break;
    }
  }
  if (route_.closed() && next_junction_ == junctions.size() && !junctions.empty()) next_junction_ = 0;
}

void RouteProgress::Update(double t_s, const Eigen::Vector2d& p_W, double yaw) {
  const double extra = started_ ? 0.0 : 1.0;  // a first fix may be a little off the start
  const world::PathProjection on =
      route_.ProjectNear(p_W, s_local_, config_.window_behind_m + extra, config_.window_ahead_m + extra);
  s_unwrapped_ += route_.Ahead(s_local_, on.s_m);
  s_local_ = on.s_m;
  started_ = true;
  lateral_m_ = on.lateral_m;
  const bool off = std::abs(on.lateral_m) > config_.corridor_half_width_m;
  if (off && !off_route_) ++corridor_exits_;
  off_route_ = off;
  if (!off) progress_m_ = std::max(progress_m_, s_unwrapped_ - route_.start_s() - jumped_m_);
  if (!route_.closed() && !off && s_local_ >= route_.Length() - 0.05) reached_end_ = true;
  EvaluateJunction(t_s, p_W, yaw);
}

void RouteProgress::Relocate(double s_m) {
  if (!std::isfinite(s_m)) throw std::invalid_argument("RouteProgress::Relocate: non-finite s");
  const double length = route_.Length();
  const double to = route_.closed() ? std::fmod(std::fmod(s_m, length) + length, length) : std::clamp(s_m, 0.0, length);
  const double jump = started_ ? route_.Ahead(s_local_, to) : 0.0;
  const auto& junctions = route_.junctions();
  // Junctions whose end lies within the jump are skipped (each checked once, in route order).
  for (std::size_t checked = 0; started_ && checked < junctions.size() && next_junction_ < junctions.size(); ++checked) {
    const double end = std::fmod(junctions[next_junction_].s_end_m, length);
    if (route_.Ahead(s_local_, end) > jump) break;
    ++next_junction_;
    if (route_.closed() && next_junction_ >= junctions.size()) next_junction_ = 0;
  }
  s_unwrapped_ += jump;
  // From here progress grows by what is driven: the jump and any stretch driven off the
  // corridor before it (where s moved on but progress did not) are left out.
  jumped_m_ = s_unwrapped_ - route_.start_s() - progress_m_;
  s_local_ = to;
  started_ = true;
  inside_square_ = false;
}

void RouteProgress::EvaluateJunction(double t_s, const Eigen::Vector2d& p_W, double yaw) {
  const auto& junctions = route_.junctions();
  if (next_junction_ >= junctions.size()) return;
  const Junction& junction = junctions[next_junction_];
  const bool inside = OutsideSquare(junction.square, p_W) < 0;
  if (inside) inside_square_ = true;
  const double past_end = route_.Ahead(std::fmod(junction.s_end_m, route_.Length()), s_local_);
  const bool passed_by_s = !off_route_ && past_end > 0.3;
  if (inside || !(inside_square_ || passed_by_s)) return;

  const world::LaneRef& expected = route_.lanes()[junction.to_lane];
  const world::Road& road = *world_.FindRoad(expected.road);
  const world::LanePath lane = world::LaneTravelPath(road, expected.lane);
  const world::PathProjection on = lane.Project(p_W);
  const bool on_expected = std::abs(on.lateral_m) <= config_.lane_match_m + road.lane_width_m / 2 &&
                           std::abs(WrapAngle(lane.HeadingAt(on.s_m) - yaw)) <= config_.lane_heading_tolerance_rad;
  if (!on_expected) {
    MissedTurn missed;
    missed.time_s = t_s;
    missed.junction = junction.intersection;
    missed.expected = expected;
    world::LaneRef actual;
    if (FindLane(world_, p_W, yaw, config_.lane_match_m, config_.lane_heading_tolerance_rad, &actual)) {
      missed.actual_road = actual.road;
      missed.actual_lane = actual.lane;
    }
    // Another lane of the same road in the same direction (a lane change at the junction) is
    // not a missed turn; the same road the other way (a turn to the wrong side) is.
    const bool same_direction_lane =
        missed.actual_road == expected.road &&
        world::LaneRunsAgainstCenterline(road, missed.actual_lane) == world::LaneRunsAgainstCenterline(road, expected.lane);
    if (!same_direction_lane) missed_.push_back(missed);
  }
  inside_square_ = false;
  ++junctions_passed_;
  ++next_junction_;
  if (route_.closed() && next_junction_ >= junctions.size()) next_junction_ = 0;
}

}  // namespace svr::scenario
