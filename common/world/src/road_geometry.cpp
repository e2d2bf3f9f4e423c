#include "svr/world/road_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace svr::world {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Left normal of a direction.
Eigen::Vector2d LeftNormal(const Eigen::Vector2d& t) { return {-t.y(), t.x()}; }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

std::size_t SegmentCount(std::size_t points, bool closed) { return closed ? points : points - 1; }

std::string SegmentName(std::size_t segment, std::size_t points) {
  return "segment " + std::to_string(segment) + " (point " + std::to_string(segment) +
         " to point " + std::to_string((segment + 1) % points) + ")";
}

void CheckLane(const Road& road, int lane) {
  if (lane < 0 || lane >= road.lanes) {
    throw std::out_of_range("road '" + road.id + "' has lanes 0.." +
                            std::to_string(road.lanes - 1) + ", not lane " + std::to_string(lane));
  }
}

}  // namespace

void ValidatePolyline(const std::vector<Eigen::Vector2d>& points, bool closed) {
  const std::size_t needed = closed ? 3 : 2;
  if (points.size() < needed) {
    throw std::invalid_argument(std::string("has ") + std::to_string(points.size()) +
                                (points.size() == 1 ? " point" : " points") + "; a" +
                                (closed ? " closed" : "n open") + " polyline needs at least " +
                                std::to_string(needed));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("point " + std::to_string(i) + " is not finite");
    }
  }
  const std::size_t segments = SegmentCount(points.size(), closed);
  for (std::size_t k = 0; k < segments; ++k) {
    const double length = (points[(k + 1) % points.size()] - points[k]).norm();
    if (length < kMinSegmentLengthM) {
      std::string message = SegmentName(k, points.size()) + " is " + Number(length) +
                            " m long, shorter than the minimum " + Number(kMinSegmentLengthM) +
                            " m";
      if (closed && k + 1 == segments) {
        message += " (a closed polyline must not repeat its first point at the end)";
      }
      throw std::invalid_argument(message);
    }
  }
  const double min_cos = std::cos(kMaxTurnAngleDeg * kPi / 180);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!closed && (i == 0 || i + 1 == points.size())) {
      continue;
    }
    const Eigen::Vector2d& previous = points[(i + points.size() - 1) % points.size()];
    const Eigen::Vector2d& next = points[(i + 1) % points.size()];
    const Eigen::Vector2d t0 = (points[i] - previous).normalized();
    const Eigen::Vector2d t1 = (next - points[i]).normalized();
    if (t0.dot(t1) < min_cos) {
      const double turn_deg = std::acos(std::clamp(t0.dot(t1), -1.0, 1.0)) * 180 / kPi;
      throw std::invalid_argument(
          "turns by " + Number(std::round(turn_deg)) + " deg at point " + std::to_string(i) +
          ", more than the " + Number(kMaxTurnAngleDeg) + " deg a polyline may turn at a vertex");
    }
  }
}

std::vector<Eigen::Vector2d> OffsetPolyline(const std::vector<Eigen::Vector2d>& points, bool closed,
                                            double offset_m) {
  ValidatePolyline(points, closed);
  const std::size_t n = points.size();
  const auto direction = [&](std::size_t segment) {
    return (points[(segment + 1) % n] - points[segment]).normalized().eval();
  };
  std::vector<Eigen::Vector2d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool has_in = closed || i > 0;
    const bool has_out = closed || i + 1 < n;
    if (has_in && has_out) {
      const Eigen::Vector2d t0 = direction((i + n - 1) % n);
      const Eigen::Vector2d t1 = direction(i);
      // Miter: d (n0 + n1) / (1 + t0.t1) lies at distance d from both offset segments.
      // ValidatePolyline bounds the turn, so 1 + t0.t1 >= 1 - cos(30 deg) stays away from 0.
      out[i] = points[i] + offset_m * (LeftNormal(t0) + LeftNormal(t1)) / (1 + t0.dot(t1));
    } else {
      out[i] = points[i] + offset_m * LeftNormal(direction(has_out ? i : i - 1));
    }
  }
  // A corner tighter than the offset pulls the offset vertices past each other.
  const std::size_t segments = SegmentCount(n, closed);
  for (std::size_t k = 0; k < segments; ++k) {
    const Eigen::Vector2d along = out[(k + 1) % n] - out[k];
    if (along.dot(direction(k)) < kMinSegmentLengthM) {
      throw std::invalid_argument(
          "the offset by " + Number(std::abs(offset_m)) + " m to the " +
          (offset_m >= 0 ? "left" : "right") + " folds back at " + SegmentName(k, n) +
          ": the corner is tighter than the offset (use a larger corner radius)");
    }
  }
  return out;
}

LanePath::LanePath(std::vector<Eigen::Vector2d> points, bool closed)
    : points_(std::move(points)), closed_(closed) {
  ValidatePolyline(points_, closed_);
  const std::size_t segments = SegmentCount(points_.size(), closed_);
  cumulative_m_.reserve(segments + 1);
  cumulative_m_.push_back(0);
  for (std::size_t k = 0; k < segments; ++k) {
    cumulative_m_.push_back(cumulative_m_.back() + (SegmentEnd(k) - points_[k]).norm());
  }
}

Eigen::Vector2d LanePath::SegmentEnd(std::size_t segment) const {
  return points_[(segment + 1) % points_.size()];
}

double LanePath::Normalize(double s_m) const {
  const double length = Length();
  if (closed_) {
    double s = std::fmod(s_m, length);
    if (s < 0) {
      s += length;
    }
    return s >= length ? 0 : s;  // -tiny + length can round to length
  }
  return std::clamp(s_m, 0.0, length);
}

std::size_t LanePath::SegmentAt(double s_m) const {
  // First cumulative value greater than s, minus one: the segment [cum[k], cum[k+1]).
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), s_m);
  const std::size_t segments = cumulative_m_.size() - 1;
  const auto k = static_cast<std::size_t>(std::distance(cumulative_m_.begin(), it));
  return std::min(k == 0 ? 0 : k - 1, segments - 1);
}

Eigen::Vector2d LanePath::PointAt(double s_m) const {
  const double s = Normalize(s_m);
  const std::size_t k = SegmentAt(s);
  const double length = cumulative_m_[k + 1] - cumulative_m_[k];
  const double t = std::clamp((s - cumulative_m_[k]) / length, 0.0, 1.0);
  return points_[k] + t * (SegmentEnd(k) - points_[k]);
}

double LanePath::HeadingAt(double s_m) const {
  const std::size_t k = SegmentAt(Normalize(s_m));
  const Eigen::Vector2d d = SegmentEnd(k) - points_[k];
  return std::atan2(d.y(), d.x());
}

PathProjection LanePath::Project(const Eigen::Vector2d& p_W) const {
  PathProjection best;
  double best_distance = std::numeric_limits<double>::infinity();
  const std::size_t segments = cumulative_m_.size() - 1;
  for (std::size_t k = 0; k < segments; ++k) {
    const Eigen::Vector2d a = points_[k];
    const Eigen::Vector2d d = SegmentEnd(k) - a;
    const double length = cumulative_m_[k + 1] - cumulative_m_[k];
    const double t = std::clamp((p_W - a).dot(d) / (length * length), 0.0, 1.0);
    const Eigen::Vector2d nearest = a + t * d;
    const double distance = (p_W - nearest).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best.s_m = cumulative_m_[k] + t * length;
      best.lateral_m = Cross(d, p_W - a) >= 0 ? distance : -distance;
    }
  }
  best.s_m = Normalize(best.s_m);
  return best;
}

LanePath RoadCenterline(const Road& road) { return LanePath(road.centerline, road.closed); }

LanePath RoadOffsetPath(const Road& road, double offset_m) {
  return LanePath(OffsetPolyline(road.centerline, road.closed, offset_m), road.closed);
}

double LaneOffset(const Road& road, int lane) {
  CheckLane(road, lane);
  return (lane + 0.5 - road.lanes / 2.0) * road.lane_width_m;
}

double LaneBoundaryOffset(const Road& road, int boundary) {
  if (boundary < 0 || boundary > road.lanes) {
    throw std::out_of_range("road '" + road.id + "' has lane boundaries 0.." +
                            std::to_string(road.lanes) + ", not boundary " +
                            std::to_string(boundary));
  }
  return (boundary - road.lanes / 2.0) * road.lane_width_m;
}

LanePath LaneCenterline(const Road& road, int lane) {
  return RoadOffsetPath(road, LaneOffset(road, lane));
}

bool LaneRunsAgainstCenterline(const Road& road, int lane) { return LaneOffset(road, lane) > 0; }

LanePath LaneTravelPath(const Road& road, int lane) {
  LanePath along = LaneCenterline(road, lane);
  if (!LaneRunsAgainstCenterline(road, lane)) {
    return along;
  }
  std::vector<Eigen::Vector2d> points = along.points();
  // Reverse; a closed path keeps its first point so s = 0 stays where it was.
  if (road.closed) {
    std::reverse(points.begin() + 1, points.end());
  } else {
    std::reverse(points.begin(), points.end());
  }
  return LanePath(std::move(points), road.closed);
}

double RoadLength(const Road& road) { return RoadCenterline(road).Length(); }

double RoadWidth(const Road& road) { return road.lanes * road.lane_width_m; }

StopLineSegment StopLineGeometry(const Road& road, const StopLine& stop_line) {
  if (stop_line.road != road.id) {
    throw std::invalid_argument("stop line '" + stop_line.id + "' is on road '" + stop_line.road +
                                "', not on road '" + road.id + "'");
  }
  const LanePath centerline = RoadCenterline(road);
  if (!(stop_line.s_m >= 0 && stop_line.s_m <= centerline.Length())) {
    throw std::invalid_argument("stop line '" + stop_line.id + "' at s = " + Number(stop_line.s_m) +
                                " m is off road '" + road.id + "' (length " +
                                Number(centerline.Length()) + " m)");
  }
  int lowest = 0;
  int highest = road.lanes - 1;
  if (!stop_line.lanes.empty()) {
    for (int lane : stop_line.lanes) {
      CheckLane(road, lane);
    }
    lowest = *std::min_element(stop_line.lanes.begin(), stop_line.lanes.end());
    highest = *std::max_element(stop_line.lanes.begin(), stop_line.lanes.end());
  }
  StopLineSegment out;
  out.road_heading = centerline.HeadingAt(stop_line.s_m);
  const Eigen::Vector2d center = centerline.PointAt(stop_line.s_m);
  const Eigen::Vector2d normal(-std::sin(out.road_heading), std::cos(out.road_heading));
  out.right_W = center + LaneBoundaryOffset(road, lowest) * normal;
  out.left_W = center + LaneBoundaryOffset(road, highest + 1) * normal;
  return out;
}

}  // namespace svr::world
