#include "triangulate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "svr/sim/obj_reader.h"
#include "svr/world/road_geometry.h"

namespace svr::sim::detail {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Shorter pieces of a marking are not painted (rounding at the ends of an interval).
constexpr double kSamePointM = 1e-9;
// Marking strips are emitted in pieces no longer than this, so the pieces inside an
// intersection square can be left out without clipping geometry.
constexpr double kMarkingPieceM = 0.05;

// Traffic-light dimensions (m): a slim post and a head with three lamps, LIMO-track scale.
constexpr double kPostSideM = 0.02;
constexpr double kHeadDepthM = 0.04;  // along the facing direction +x
constexpr double kHeadWidthM = 0.05;
constexpr double kHeadHeightM = 0.13;
constexpr double kLampSideM = 0.03;
constexpr double kLampSpacingM = 0.04;
constexpr double kLampProudM = 0.001;  // lamps sit this far in front of the head's face

std::string Quoted(const std::string& kind, const std::string& id) {
  return "Scene: " + kind + " '" + id + "'";
}

void RequirePositive(double value, const std::string& who, const char* field) {
  if (!(value > 0) || !std::isfinite(value)) {
    std::ostringstream message;
    message << who << ": " << field << " must be finite and > 0, got " << value;
    throw std::invalid_argument(message.str());
  }
}

Eigen::Isometry3d PlanarPose(const world::Pose2& pose, double z) {
  Eigen::Isometry3d X = pose.ToIsometry();
  X.translation().z() = z;
  return X;
}

Vector2d Left(const Vector2d& t) { return Vector2d(-t.y(), t.x()); }

Vector3d At(const Vector2d& p, double z) { return Vector3d(p.x(), p.y(), z); }

class MaterialTable {
 public:
  MaterialTable(const world::World& world, std::deque<world::Material>& store) : store_(store) {
    for (const auto& [name, material] : world.materials) {
      if (!(material.pattern_scale_m > 0) || !std::isfinite(material.pattern_scale_m)) {
        std::ostringstream message;
        message << "Scene: material '" << name << "': pattern_scale_m must be finite and > 0, got "
                << material.pattern_scale_m;
        throw std::invalid_argument(message.str());
      }
      store_.push_back(material);
      if (store_.back().name.empty()) store_.back().name = name;
      by_name_[name] = &store_.back();
    }
  }

  const world::Material* Get(const std::string& name, const std::string& who) const {
    const auto it = by_name_.find(name);
    if (it == by_name_.end()) {
      throw std::invalid_argument(who + ": material '" + name +
                                  "' is not defined in World::materials");
    }
    return it->second;
  }

  const world::Material* GetOr(const std::string& name, const world::Material& fallback) {
    const auto it = by_name_.find(name);
    if (it != by_name_.end()) return it->second;
    return Add(fallback);
  }

  world::Material* Add(const world::Material& material) {
    store_.push_back(material);
    return &store_.back();
  }

 private:
  std::deque<world::Material>& store_;
  std::map<std::string, const world::Material*> by_name_;
};

// world::OffsetPolyline, its message prefixed with the object it is about.
std::vector<Vector2d> Offset(const std::vector<Vector2d>& p, bool closed, double d,
                             const std::string& who, const char* field) {
  try {
    return world::OffsetPolyline(p, closed, d);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(who + ": " + field + ": " + e.what());
  }
}

// Segment endpoints (i, i + 1) of a polyline, with the closing one when closed.
std::size_t SegmentCount(std::size_t points, bool closed) { return closed ? points : points - 1; }

double Length(const std::vector<Vector2d>& p, bool closed) {
  double length = 0;
  for (std::size_t i = 0; i < SegmentCount(p.size(), closed); ++i) {
    length += (p[(i + 1) % p.size()] - p[i]).norm();
  }
  return length;
}

// The frame of a road or wall (perturbation.h): at the first vertex, x along the first segment.
Eigen::Isometry3d PolylineFrame(const std::vector<Vector2d>& p) {
  world::Pose2 pose;
  pose.x = p[0].x();
  pose.y = p[0].y();
  const Vector2d t = p[1] - p[0];
  pose.yaw = std::atan2(t.y(), t.x());
  return pose.ToIsometry();
}

struct Square {
  Vector2d center;
  double half;
  bool Contains(const Vector2d& p) const {
    return std::abs(p.x() - center.x()) < half && std::abs(p.y() - center.y()) < half;
  }
};

// A painted strip of half-width hw along polyline q over arc lengths [s0, s1], in pieces of
// at most kMarkingPieceM; pieces whose middle lies inside an intersection are left out.
void AddStrip(TriangleSoup& soup, const std::vector<Vector2d>& q, bool closed, double s0, double s1,
              double hw, const std::vector<Square>& keep_out, const world::Material* m,
              world::InstanceId id) {
  double at = 0;
  for (std::size_t i = 0; i < SegmentCount(q.size(), closed); ++i) {
    const Vector2d a = q[i];
    const Vector2d b = q[(i + 1) % q.size()];
    const double length = (b - a).norm();
    const double from = std::max(s0, at);
    const double to = std::min(s1, at + length);
    if (to > from && length > kSamePointM) {
      const Vector2d t = (b - a) / length;
      const Vector2d side = Left(t) * hw;
      const int pieces = static_cast<int>(std::ceil((to - from) / kMarkingPieceM));
      for (int k = 0; k < pieces; ++k) {
        const double u0 = from + (to - from) * k / pieces - at;
        const double u1 = from + (to - from) * (k + 1) / pieces - at;
        const Vector2d p0 = a + t * u0;
        const Vector2d p1 = a + t * u1;
        const Vector2d middle = 0.5 * (p0 + p1);
        if (std::any_of(keep_out.begin(), keep_out.end(),
                        [&](const Square& sq) { return sq.Contains(middle); })) {
          continue;
        }
        soup.AddQuad(At(p0 - side, kMarkingZ), At(p1 - side, kMarkingZ), At(p1 + side, kMarkingZ),
                     At(p0 + side, kMarkingZ), m, id);
      }
    }
    at += length;
  }
}

void AddRoad(TriangleSoup& soup, const world::Road& road, MaterialTable& materials,
             const std::vector<Square>& intersections) {
  const std::string who = Quoted("road", road.id);
  if (road.lanes < 1) {
    throw std::invalid_argument(who + ": lanes must be >= 1, got " + std::to_string(road.lanes));
  }
  RequirePositive(road.lane_width_m, who, "lane_width_m");
  const std::vector<Vector2d>& c = road.centerline;
  const double half = 0.5 * world::RoadWidth(road);
  const std::vector<Vector2d> left = Offset(c, road.closed, half, who, "centerline");
  const std::vector<Vector2d> right = Offset(c, road.closed, -half, who, "centerline");
  const world::Material* surface = materials.Get(road.material, who);
  soup.BeginFrame(PolylineFrame(c));
  for (std::size_t i = 0; i < SegmentCount(c.size(), road.closed); ++i) {
    const std::size_t j = (i + 1) % c.size();
    soup.AddQuad(At(right[i], kRoadZ), At(right[j], kRoadZ), At(left[j], kRoadZ),
                 At(left[i], kRoadZ), surface, road.instance);
  }

  if (road.marking_width_m <= 0) return;
  const world::Material* paint = materials.Get(road.marking_material, who);
  const double hw = 0.5 * road.marking_width_m;
  for (int k = 0; k <= road.lanes; ++k) {
    // Edge lines are painted just inside the road's edge; lane lines on the boundary.
    double offset = world::LaneBoundaryOffset(road, k);
    if (k == 0) offset += hw;
    if (k == road.lanes) offset -= hw;
    const std::vector<Vector2d> line = Offset(c, road.closed, offset, who, "marking");
    const double length = Length(line, road.closed);
    const bool edge = k == 0 || k == road.lanes;
    if (edge || !road.dashed_center) {
      AddStrip(soup, line, road.closed, 0, length, hw, intersections, paint, road.instance);
      continue;
    }
    RequirePositive(road.dash_length_m, who, "dash_length_m");
    if (!(road.gap_length_m >= 0)) {
      throw std::invalid_argument(who + ": gap_length_m must be >= 0, got " +
                                  std::to_string(road.gap_length_m));
    }
    for (double s = 0; s < length; s += road.dash_length_m + road.gap_length_m) {
      AddStrip(soup, line, road.closed, s, std::min(s + road.dash_length_m, length), hw,
               intersections, paint, road.instance);
    }
  }
}

void AddStopLine(TriangleSoup& soup, const world::StopLine& stop, const world::World& world,
                 MaterialTable& materials) {
  const std::string who = Quoted("stop line", stop.id);
  const world::Road* road = nullptr;
  for (const auto& r : world.roads) {
    if (r.id == stop.road) road = &r;
  }
  if (road == nullptr) {
    throw std::invalid_argument(who + ": road '" + stop.road + "' does not exist");
  }
  RequirePositive(stop.width_m, who, "width_m");
  const world::Material* m = materials.Get(stop.material, who);
  world::StopLineSegment bar;
  try {
    bar = world::StopLineGeometry(*road, stop);
  } catch (const std::exception& e) {
    throw std::invalid_argument(who + ": " + e.what());
  }
  const Vector2d t(std::cos(bar.road_heading), std::sin(bar.road_heading));
  const Vector2d along = t * (0.5 * stop.width_m);
  soup.BeginFrame(PolylineFrame(road->centerline));
  soup.AddQuad(At(bar.right_W - along, kMarkingZ), At(bar.right_W + along, kMarkingZ),
               At(bar.left_W + along, kMarkingZ), At(bar.left_W - along, kMarkingZ), m,
               stop.instance);
}

void AddWall(TriangleSoup& soup, const world::Wall& wall, MaterialTable& materials) {
  const std::string who = Quoted("wall", wall.id);
  RequirePositive(wall.height_m, who, "height_m");
  RequirePositive(wall.thickness_m, who, "thickness_m");
  const std::vector<Vector2d>& p = wall.polyline;
  const std::vector<Vector2d> l = Offset(p, wall.closed, 0.5 * wall.thickness_m, who, "polyline");
  const std::vector<Vector2d> r = Offset(p, wall.closed, -0.5 * wall.thickness_m, who, "polyline");
  const world::Material* m = materials.Get(wall.material, who);
  const double h = wall.height_m;
  soup.BeginFrame(PolylineFrame(p));
  for (std::size_t i = 0; i < SegmentCount(p.size(), wall.closed); ++i) {
    const std::size_t j = (i + 1) % p.size();
    soup.AddQuad(At(r[i], h), At(r[j], h), At(l[j], h), At(l[i], h), m, wall.instance);  // top
    soup.AddQuad(At(l[i], 0), At(l[i], h), At(l[j], h), At(l[j], 0), m, wall.instance);  // left
    soup.AddQuad(At(r[i], 0), At(r[j], 0), At(r[j], h), At(r[i], h), m, wall.instance);  // right
  }
  if (!wall.closed) {
    const std::size_t e = p.size() - 1;
    soup.AddQuad(At(r[0], 0), At(r[0], h), At(l[0], h), At(l[0], 0), m, wall.instance);
    soup.AddQuad(At(r[e], 0), At(l[e], 0), At(l[e], h), At(r[e], h), m, wall.instance);
  }
}

void AddCylinder(TriangleSoup& soup, const world::Cylinder& cylinder, int sides,
                 MaterialTable& materials) {
  const std::string who = Quoted("cylinder", cylinder.id);
  RequirePositive(cylinder.radius_m, who, "radius_m");
  RequirePositive(cylinder.height_m, who, "height_m");
  if (!cylinder.center.allFinite()) throw std::invalid_argument(who + ": center is not finite");
  const world::Material* m = materials.Get(cylinder.material, who);
  const double h = cylinder.height_m;
  const Vector3d top_center = At(cylinder.center, h);
  soup.BeginFrame(Eigen::Isometry3d(Eigen::Translation3d(At(cylinder.center, 0))));
  for (int k = 0; k < sides; ++k) {
    const double a0 = 2 * M_PI * k / sides;
    const double a1 = 2 * M_PI * (k + 1) / sides;
    const Vector2d p0 = cylinder.center + cylinder.radius_m * Vector2d(std::cos(a0), std::sin(a0));
    const Vector2d p1 = cylinder.center + cylinder.radius_m * Vector2d(std::cos(a1), std::sin(a1));
    soup.AddQuad(At(p0, 0), At(p1, 0), At(p1, h), At(p0, h), m, cylinder.instance);
    soup.AddTriangle(top_center, At(p0, h), At(p1, h), m, cylinder.instance);
  }
}

void AddTrafficLight(TriangleSoup& soup, const world::TrafficLight& light, MaterialTable& materials,
                     TrafficLamps& lamps) {
  const std::string who = Quoted("traffic light", light.id);
  RequirePositive(light.height_m, who, "height_m");
  if (light.phases.empty()) throw std::invalid_argument(who + ": phases must not be empty");
  for (std::size_t i = 0; i < light.phases.size(); ++i) {
    if (!(light.phases[i].duration_s > 0)) {
      throw std::invalid_argument(who + ": phases[" + std::to_string(i) +
                                  "].duration_s must be > 0, got " +
                                  std::to_string(light.phases[i].duration_s));
    }
  }
  world::Material housing_default;
  housing_default.name = "light_housing";
  housing_default.base_color = Eigen::Vector3f(0.08F, 0.08F, 0.08F);
  housing_default.reflectivity = 0.1;
  const world::Material* housing = materials.GetOr("light_housing", housing_default);

  const Eigen::Isometry3d X_world_light = PlanarPose(light.pose, 0);
  soup.BeginFrame(X_world_light);
  const double post_height = light.height_m - 0.5 * kHeadHeightM;
  if (post_height > 0) {
    AddBox(soup, X_world_light, Vector3d(kPostSideM, kPostSideM, post_height), housing,
           light.instance);
  }
  Eigen::Isometry3d X_world_head = X_world_light;
  X_world_head.translate(Vector3d(0, 0, light.height_m - 0.5 * kHeadHeightM));
  AddBox(soup, X_world_head, Vector3d(kHeadDepthM, kHeadWidthM, kHeadHeightM), housing,
         light.instance);

  TrafficLamps::Light lamp_set;
  lamp_set.light = light;
  const world::LightState order[3] = {world::LightState::kRed, world::LightState::kYellow,
                                      world::LightState::kGreen};
  const char* names[3] = {"lamp_red", "lamp_yellow", "lamp_green"};
  const double x = 0.5 * kHeadDepthM + kLampProudM;
  const double hs = 0.5 * kLampSideM;
  for (int k = 0; k < 3; ++k) {
    world::Material lamp;
    lamp.name = names[k];
    lamp.base_color = LampColor(order[k], false);
    lamp.reflectivity = 0.6;
    world::Material* stored = materials.Add(lamp);
    lamp_set.lamp[static_cast<std::size_t>(k)] = stored;
    const double z = light.height_m + (1 - k) * kLampSpacingM;  // red on top
    const auto corner = [&](double y, double dz) { return X_world_light * Vector3d(x, y, z + dz); };
    soup.AddQuad(corner(-hs, -hs), corner(hs, -hs), corner(hs, hs), corner(-hs, hs), stored,
                 light.instance);
  }
  lamps.lights.push_back(lamp_set);
}

void AddMesh(TriangleSoup& soup, const world::Mesh& mesh, const world::World& world,
             MaterialTable& materials) {
  const std::string who = Quoted("mesh", mesh.id);
  RequirePositive(mesh.scale, who, "scale");
  const world::Material* m = materials.Get(mesh.material, who);
  std::filesystem::path path(mesh.path);
  if (path.is_relative() && !world.source_path.empty()) {
    path = std::filesystem::path(world.source_path).parent_path() / path;
  }
  const TriangleMesh obj = ReadObj(path.string());
  const Eigen::Isometry3d X_world_mesh = PlanarPose(mesh.pose, mesh.base_z_m);
  soup.BeginFrame(X_world_mesh);
  for (const auto& tri : obj.triangles) {
    soup.AddTriangle(X_world_mesh * (mesh.scale * obj.vertices[static_cast<std::size_t>(tri[0])]),
                     X_world_mesh * (mesh.scale * obj.vertices[static_cast<std::size_t>(tri[1])]),
                     X_world_mesh * (mesh.scale * obj.vertices[static_cast<std::size_t>(tri[2])]),
                     m, mesh.instance);
  }
}

}  // namespace

void TriangleSoup::AddTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                               const world::Material* m, world::InstanceId id) {
  const auto base = static_cast<unsigned>(vertices.size());
  vertices.push_back(a.cast<float>());
  vertices.push_back(b.cast<float>());
  vertices.push_back(c.cast<float>());
  triangles.push_back({base, base + 1, base + 2});
  material.push_back(m);
  instance.push_back(id);
  frame.push_back(current_frame);
}

void TriangleSoup::BeginFrame(const Eigen::Isometry3d& X_world_frame) {
  current_frame = static_cast<std::uint32_t>(X_frame_world.size());
  X_frame_world.push_back(X_world_frame.inverse(Eigen::Isometry).cast<float>());
}

void TriangleSoup::AddQuad(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                           const Vector3d& d, const world::Material* m, world::InstanceId id) {
  AddTriangle(a, b, c, m, id);
  AddTriangle(a, c, d, m, id);
}

void AddBox(TriangleSoup& soup, const Eigen::Isometry3d& X_world_box, const Vector3d& size,
            const world::Material* m, world::InstanceId id) {
  const double x = 0.5 * size.x();
  const double y = 0.5 * size.y();
  const double z = size.z();
  const auto v = [&](double sx, double sy, double sz) {
    return X_world_box * Vector3d(sx * x, sy * y, sz * z);
  };
  // Each face counter-clockwise seen from outside.
  soup.AddQuad(v(1, -1, 0), v(1, 1, 0), v(1, 1, 1), v(1, -1, 1), m, id);      // +x
  soup.AddQuad(v(-1, 1, 0), v(-1, -1, 0), v(-1, -1, 1), v(-1, 1, 1), m, id);  // -x
  soup.AddQuad(v(1, 1, 0), v(-1, 1, 0), v(-1, 1, 1), v(1, 1, 1), m, id);      // +y
  soup.AddQuad(v(-1, -1, 0), v(1, -1, 0), v(1, -1, 1), v(-1, -1, 1), m, id);  // -y
  soup.AddQuad(v(-1, -1, 1), v(1, -1, 1), v(1, 1, 1), v(-1, 1, 1), m, id);    // top
  soup.AddQuad(v(-1, 1, 0), v(1, 1, 0), v(1, -1, 0), v(-1, -1, 0), m, id);    // bottom
}

std::vector<Eigen::Vector3f> FaceNormals(const TriangleSoup& soup) {
  std::vector<Eigen::Vector3f> normals(soup.triangles.size());
  for (std::size_t i = 0; i < soup.triangles.size(); ++i) {
    const auto& t = soup.triangles[i];
    const Vector3d a = soup.vertices[t[0]].cast<double>();
    const Vector3d b = soup.vertices[t[1]].cast<double>();
    const Vector3d c = soup.vertices[t[2]].cast<double>();
    const Vector3d n = (b - a).cross(c - a);
    const double norm = n.norm();
    normals[i] = norm > 0 ? Eigen::Vector3f((n / norm).cast<float>()) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

std::vector<std::uint8_t> TextureAxes(const TriangleSoup& soup,
                                      const std::vector<Eigen::Vector3f>& normals) {
  std::vector<std::uint8_t> axes(normals.size());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3f n = (soup.X_frame_world[soup.frame[i]].linear() * normals[i]).cwiseAbs();
    axes[i] = n.x() >= n.y() && n.x() >= n.z() ? 0 : (n.y() >= n.z() ? 1 : 2);
  }
  return axes;
}

Eigen::Vector3f LampColor(world::LightState lamp, bool lit) {
  switch (lamp) {
    case world::LightState::kRed:
      return lit ? Eigen::Vector3f(1.0F, 0.05F, 0.02F) : Eigen::Vector3f(0.15F, 0.02F, 0.02F);
    case world::LightState::kYellow:
      return lit ? Eigen::Vector3f(1.0F, 0.75F, 0.0F) : Eigen::Vector3f(0.15F, 0.12F, 0.02F);
    case world::LightState::kGreen:
      break;
  }
  return lit ? Eigen::Vector3f(0.1F, 1.0F, 0.3F) : Eigen::Vector3f(0.02F, 0.12F, 0.05F);
}

void LightLamps(TrafficLamps& lamps, double t_s) {
  const world::LightState order[3] = {world::LightState::kRed, world::LightState::kYellow,
                                      world::LightState::kGreen};
  for (auto& light : lamps.lights) {
    const world::LightState state = light.light.StateAt(t_s);
    for (std::size_t k = 0; k < 3; ++k) {
      light.lamp[k]->base_color = LampColor(order[k], order[k] == state);
    }
  }
}

TriangleSoup Triangulate(const world::World& world, const SceneOptions& options,
                         std::deque<world::Material>& materials, TrafficLamps& lamps) {
  MaterialTable table(world, materials);
  TriangleSoup soup;

  RequirePositive(world.ground_size_m, "Scene: world", "ground_size_m");
  const world::Material* ground = table.Get(world.ground_material, "Scene: ground");
  const double g = 0.5 * world.ground_size_m;
  const Eigen::Isometry3d X_world_ground = world.ground_pose.ToIsometry();
  soup.BeginFrame(X_world_ground);
  soup.AddQuad(X_world_ground * Vector3d(-g, -g, 0), X_world_ground * Vector3d(g, -g, 0),
               X_world_ground * Vector3d(g, g, 0), X_world_ground * Vector3d(-g, g, 0), ground,
               world.ground_instance);

  std::vector<Square> squares;
  for (const auto& intersection : world.intersections) {
    const std::string who = Quoted("intersection", intersection.id);
    RequirePositive(intersection.size_m, who, "size_m");
    const world::Material* m = table.Get(intersection.material, who);
    const double h = 0.5 * intersection.size_m;
    const Vector2d c = intersection.center;
    soup.BeginFrame(Eigen::Isometry3d(Eigen::Translation3d(At(c, 0))));
    soup.AddQuad(At(c + Vector2d(-h, -h), kIntersectionZ), At(c + Vector2d(h, -h), kIntersectionZ),
                 At(c + Vector2d(h, h), kIntersectionZ), At(c + Vector2d(-h, h), kIntersectionZ), m,
                 intersection.instance);
    squares.push_back({c, h});
  }
  for (const auto& road : world.roads) AddRoad(soup, road, table, squares);
  for (const auto& stop : world.stop_lines) AddStopLine(soup, stop, world, table);
  for (const auto& wall : world.walls) AddWall(soup, wall, table);
  for (const auto& box : world.boxes) {
    const std::string who = Quoted("box", box.id);
    RequirePositive(box.size.x(), who, "size.x");
    RequirePositive(box.size.y(), who, "size.y");
    RequirePositive(box.size.z(), who, "size.z");
    const Eigen::Isometry3d X_world_box = PlanarPose(box.pose, box.base_z_m);
    soup.BeginFrame(X_world_box);
    AddBox(soup, X_world_box, box.size, table.Get(box.material, who), box.instance);
  }
  for (const auto& cylinder : world.cylinders) {
    AddCylinder(soup, cylinder, options.cylinder_sides, table);
  }
  for (const auto& light : world.traffic_lights) AddTrafficLight(soup, light, table, lamps);
  for (const auto& mesh : world.meshes) AddMesh(soup, mesh, world, table);

  LightLamps(lamps, 0.0);
  return soup;
}

}  // namespace svr::sim::detail
