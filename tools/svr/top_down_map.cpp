#include "top_down_map.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "svr/world/road_geometry.h"

namespace svr::cli {
namespace {

cv::Scalar Bgr(const Eigen::Vector3f& rgb) {
  return cv::Scalar(255 * rgb.z(), 255 * rgb.y(), 255 * rgb.x());
}

class Canvas {
 public:
  Canvas(double size_m, double pixels_per_metre)
      : scale_(pixels_per_metre), half_(size_m / 2),
        image_(static_cast<int>(size_m * pixels_per_metre), static_cast<int>(size_m * pixels_per_metre), CV_8UC3) {}

  cv::Point ToPixel(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround((p.x() + half_) * scale_)), static_cast<int>(std::lround((half_ - p.y()) * scale_))};
  }
  double scale() const { return scale_; }
  cv::Mat& image() { return image_; }

  void Polygon(const std::vector<Eigen::Vector2d>& points, const cv::Scalar& color) {
    std::vector<cv::Point> pixels;
    for (const auto& p : points) pixels.push_back(ToPixel(p));
    cv::fillPoly(image_, std::vector<std::vector<cv::Point>>{pixels}, color, cv::LINE_AA);
  }
  void Polyline(const std::vector<Eigen::Vector2d>& points, bool closed, const cv::Scalar& color, double width_m) {
    std::vector<cv::Point> pixels;
    for (const auto& p : points) pixels.push_back(ToPixel(p));
    cv::polylines(image_, pixels, closed, color, std::max(1, static_cast<int>(std::lround(width_m * scale_))), cv::LINE_AA);
  }
  void Rectangle(const vehicle::Footprint& footprint, const cv::Scalar& fill, const cv::Scalar& edge) {
    const auto corners = footprint.Corners();
    Polygon({corners.begin(), corners.end()}, fill);
    Polyline({corners.begin(), corners.end()}, true, edge, 0.01);
    // A nose mark shows the heading.
    Polyline({footprint.center, footprint.center + footprint.half_length * footprint.AxisX()}, false, edge, 0.015);
  }

 private:
  double scale_;
  double half_;
  cv::Mat image_;
};

/// A road's area as a ring of its two edges.
std::vector<Eigen::Vector2d> RoadArea(const world::Road& road) {
  const world::LanePath right = world::RoadOffsetPath(road, world::LaneBoundaryOffset(road, 0));
  const world::LanePath left = world::RoadOffsetPath(road, world::LaneBoundaryOffset(road, road.lanes));
  std::vector<Eigen::Vector2d> area = right.points();
  area.insert(area.end(), left.points().rbegin(), left.points().rend());
  return area;
}

}  // namespace

cv::Mat DrawTopDown(const world::World& world, const MapOverlay& overlay, double pixels_per_metre) {
  Canvas canvas(world.ground_size_m, pixels_per_metre);
  canvas.image().setTo(Bgr(world.MaterialNamed(world.ground_material).base_color));

  for (const world::Road& road : world.roads) {
    const cv::Scalar asphalt = Bgr(world.MaterialNamed(road.material).base_color);
    if (road.closed) {
      // A loop is not a simple polygon: draw it as a wide closed stroke instead.
      canvas.Polyline(world::RoadCenterline(road).points(), true, asphalt, world::RoadWidth(road));
    } else {
      canvas.Polygon(RoadArea(road), asphalt);
    }
  }
  for (const world::Intersection& intersection : world.intersections) {
    const double h = intersection.size_m / 2;
    const Eigen::Vector2d c = intersection.center;
    canvas.Polygon({c + Eigen::Vector2d(-h, -h), c + Eigen::Vector2d(h, -h), c + Eigen::Vector2d(h, h),
                    c + Eigen::Vector2d(-h, h)},
                   Bgr(world.MaterialNamed(intersection.material).base_color));
  }
  for (const world::Road& road : world.roads) {
    if (road.marking_width_m <= 0) continue;
    const cv::Scalar paint = Bgr(world.MaterialNamed(road.marking_material).base_color);
    for (int boundary = 0; boundary <= road.lanes; ++boundary) {
      canvas.Polyline(world::RoadOffsetPath(road, world::LaneBoundaryOffset(road, boundary)).points(), road.closed,
                      paint, road.marking_width_m);
    }
  }
  for (const world::StopLine& stop : world.stop_lines) {
    const world::Road* road = world.FindRoad(stop.road);
    if (road == nullptr) continue;
    const world::StopLineSegment segment = world::StopLineGeometry(*road, stop);
    canvas.Polyline({segment.right_W, segment.left_W}, false, Bgr(world.MaterialNamed(stop.material).base_color),
                    stop.width_m);
  }
  for (const world::Wall& wall : world.walls) {
    canvas.Polyline(wall.polyline, wall.closed, Bgr(world.MaterialNamed(wall.material).base_color), wall.thickness_m);
  }
  for (const world::Box& box : world.boxes) {
    vehicle::Footprint footprint;
    footprint.center = {box.pose.x, box.pose.y};
    footprint.yaw = box.pose.yaw;
    footprint.half_length = box.size.x() / 2;
    footprint.half_width = box.size.y() / 2;
    const auto corners = footprint.Corners();
    canvas.Polygon({corners.begin(), corners.end()}, Bgr(world.MaterialNamed(box.material).base_color));
    canvas.Polyline({corners.begin(), corners.end()}, true, cv::Scalar(40, 40, 40), 0.01);
  }
  for (const world::Cylinder& cylinder : world.cylinders) {
    cv::circle(canvas.image(), canvas.ToPixel(cylinder.center),
               std::max(1, static_cast<int>(cylinder.radius_m * canvas.scale())),
               Bgr(world.MaterialNamed(cylinder.material).base_color), cv::FILLED, cv::LINE_AA);
  }
  for (const world::TrafficLight& light : world.traffic_lights) {
    const world::LightState state = light.StateAt(overlay.time_s);
    const cv::Scalar color = state == world::LightState::kGreen    ? cv::Scalar(60, 200, 60)
                             : state == world::LightState::kYellow ? cv::Scalar(40, 200, 230)
                                                                    : cv::Scalar(50, 50, 230);
    const cv::Point at = canvas.ToPixel({light.pose.x, light.pose.y});
    cv::circle(canvas.image(), at, std::max(3, static_cast<int>(0.08 * canvas.scale())), color, cv::FILLED, cv::LINE_AA);
    cv::circle(canvas.image(), at, std::max(3, static_cast<int>(0.08 * canvas.scale())), cv::Scalar(20, 20, 20), 1,
               cv::LINE_AA);
  }
  if (overlay.trajectory.size() >= 2) canvas.Polyline(overlay.trajectory, false, cv::Scalar(220, 120, 30), 0.02);
  for (const MapPath& path : overlay.paths) {
    if (path.points.size() >= 2) canvas.Polyline(path.points, false, path.bgr, path.width_m);
  }
  for (const auto& agent : overlay.agents) canvas.Rectangle(agent, cv::Scalar(40, 40, 210), cv::Scalar(10, 10, 90));
  for (const auto& ego : overlay.egos) canvas.Rectangle(ego, cv::Scalar(230, 150, 40), cv::Scalar(100, 50, 0));
  for (const LidarPoint& point : overlay.scan) {
    const Eigen::Vector3d p_world = overlay.X_world_lidar * point.position.cast<double>();
    cv::circle(canvas.image(), canvas.ToPixel(p_world.head<2>()), 1, cv::Scalar(230, 40, 230), cv::FILLED);
  }
  if (!overlay.caption.empty()) {
    cv::putText(canvas.image(), overlay.caption, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 3,
                cv::LINE_AA);
    cv::putText(canvas.image(), overlay.caption, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(20, 20, 20), 1,
                cv::LINE_AA);
  }
  return canvas.image();
}

cv::Mat CropTopDown(const cv::Mat& map, const world::World& world, const Eigen::Vector2d& center_W, double width_m,
                    double height_m, double pixels_per_metre) {
  const double half = world.ground_size_m / 2;
  // Pixel coordinates as DrawTopDown uses them (the ground square centred at the origin).
  const int u0 = static_cast<int>(std::lround((center_W.x() - width_m / 2 + half) * pixels_per_metre));
  const int v0 = static_cast<int>(std::lround((half - center_W.y() - height_m / 2) * pixels_per_metre));
  cv::Rect rect(u0, v0, static_cast<int>(width_m * pixels_per_metre), static_cast<int>(height_m * pixels_per_metre));
  rect &= cv::Rect(0, 0, map.cols, map.rows);
  return map(rect).clone();
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> ContentBounds(const world::World& world, double margin_m) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto add = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& road : world.roads) {
    for (const auto& p : road.centerline) add(p);
  }
  for (const auto& wall : world.walls) {
    for (const auto& p : wall.polyline) add(p);
  }
  for (const auto& box : world.boxes) add({box.pose.x, box.pose.y});
  for (const auto& cylinder : world.cylinders) add(cylinder.center);
  if (!std::isfinite(lo.x())) return {Eigen::Vector2d::Constant(-1), Eigen::Vector2d::Constant(1)};
  return {lo - Eigen::Vector2d::Constant(margin_m), hi + Eigen::Vector2d::Constant(margin_m)};
}

}  // namespace svr::cli
