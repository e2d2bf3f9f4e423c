#include "svr/vehicle/footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace svr::vehicle {

namespace {

// p_world in the rectangle's own frame (origin at its centre, x along its length).
Eigen::Vector2d ToLocal(const Footprint& f, const Eigen::Vector2d& p_world) {
  const Eigen::Vector2d d = p_world - f.center;
  return {d.dot(f.AxisX()), d.dot(f.AxisY())};
}

// Half the extent of `f` projected on the unit axis `u`.
double ProjectedRadius(const Footprint& f, const Eigen::Vector2d& u) {
  return f.half_length * std::abs(u.dot(f.AxisX())) + f.half_width * std::abs(u.dot(f.AxisY()));
}

}  // namespace

Eigen::Vector2d Footprint::AxisX() const { return {std::cos(yaw), std::sin(yaw)}; }

Eigen::Vector2d Footprint::AxisY() const { return {-std::sin(yaw), std::cos(yaw)}; }

std::array<Eigen::Vector2d, 4> Footprint::Corners() const {
  const Eigen::Vector2d ex = half_length * AxisX();
  const Eigen::Vector2d ey = half_width * AxisY();
  return {center + ex + ey, center - ex + ey, center - ex - ey, center + ex - ey};
}

bool Footprint::Contains(const Eigen::Vector2d& p_world) const {
  const Eigen::Vector2d p = ToLocal(*this, p_world);
  return std::abs(p.x()) <= half_length && std::abs(p.y()) <= half_width;
}

Footprint Footprint::Inflated(double margin_m) const {
  Footprint f = *this;
  f.half_length = std::max(0.0, half_length + margin_m);
  f.half_width = std::max(0.0, half_width + margin_m);
  return f;
}

Footprint FootprintOf(const VehicleState& state, const VehicleParams& params) {
  Footprint f;
  f.yaw = state.yaw;
  f.center = Eigen::Vector2d(state.x, state.y) + params.footprint_center_offset_m * f.AxisX();
  f.half_length = 0.5 * params.length_m;
  f.half_width = 0.5 * params.width_m;
  return f;
}

bool Overlaps(const Footprint& a, const Footprint& b) {
  const Eigen::Vector2d d = b.center - a.center;
  for (const Eigen::Vector2d& u : {a.AxisX(), a.AxisY(), b.AxisX(), b.AxisY()}) {
    if (std::abs(d.dot(u)) > ProjectedRadius(a, u) + ProjectedRadius(b, u)) return false;
  }
  return true;
}

double Distance(const Footprint& footprint, const Eigen::Vector2d& p_world) {
  const Eigen::Vector2d p = ToLocal(footprint, p_world);
  const Eigen::Vector2d outside(std::max(0.0, std::abs(p.x()) - footprint.half_length),
                                std::max(0.0, std::abs(p.y()) - footprint.half_width));
  return outside.norm();
}

double Distance(const Footprint& a, const Footprint& b) {
  if (Overlaps(a, b)) return 0.0;
  // Disjoint: the closest points are a corner of one rectangle and the other rectangle's
  // boundary, and the distance of a point to a rectangle has a closed form.
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& corner : a.Corners()) best = std::min(best, Distance(b, corner));
  for (const Eigen::Vector2d& corner : b.Corners()) best = std::min(best, Distance(a, corner));
  return best;
}

}  // namespace svr::vehicle
