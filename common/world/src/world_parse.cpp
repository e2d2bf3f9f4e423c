#include "world_parse.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "svr/world/road_geometry.h"

namespace svr::world::parse {

namespace {

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The largest magnitude of a number in a world file (m, deg, s). A world spans kilometres at
// most; a box or a road point at 1e30 would give geometry the triangulator, the ray tracer
// and the image writers cannot handle.
constexpr double kMaxMagnitude = 1e6;

double CheckFinite(const ConfigNode& node, const std::string& key, double value) {
  if (!std::isfinite(value)) {
    throw node.Error(key, "must be a finite number, got " + Number(value));
  }
  if (std::abs(value) > kMaxMagnitude) {
    throw node.Error(key, "must be within +-" + Number(kMaxMagnitude) + ", got " + Number(value));
  }
  return value;
}

double CheckPositive(const ConfigNode& node, const std::string& key, double value) {
  if (!(value > 0) || !std::isfinite(value)) {
    throw node.Error(key, "must be > 0, got " + Number(value));
  }
  return CheckFinite(node, key, value);
}

Pose2 PoseFields(const ConfigNode& node) {
  Pose2 pose;
  pose.x = Finite(node, "x");
  pose.y = Finite(node, "y");
  pose.yaw = Finite(node, "yaw_deg", 0.0) * kDegToRad;
  return pose;
}

Pattern PatternNamed(const ConfigNode& node, const std::string& key, Pattern default_value) {
  if (!node.Has(key)) {
    return default_value;
  }
  const std::string text = node.Get<std::string>(key);
  if (text == "solid") {
    return Pattern::kSolid;
  }
  if (text == "checker") {
    return Pattern::kChecker;
  }
  if (text == "stripes") {
    return Pattern::kStripes;
  }
  if (text == "noise") {
    return Pattern::kNoise;
  }
  throw node.Error(key,
                   "unknown pattern '" + text + "'; expected solid, checker, stripes or noise");
}

LightState StateNamed(const ConfigNode& node, const std::string& key) {
  const std::string text = node.Get<std::string>(key);
  if (text == "red") {
    return LightState::kRed;
  }
  if (text == "yellow") {
    return LightState::kYellow;
  }
  if (text == "green") {
    return LightState::kGreen;
  }
  throw node.Error(key, "unknown light state '" + text + "'; expected red, yellow or green");
}

// Both sides of a polyline offset by half a width must be simple (no fold-back at corners).
void CheckOffsets(const ConfigNode& node, const std::string& key,
                  const std::vector<Eigen::Vector2d>& points, bool closed, double width_m,
                  const std::string& what) {
  for (const double side : {-0.5, 0.5}) {
    try {
      OffsetPolyline(points, closed, side * width_m);
    } catch (const std::invalid_argument& e) {
      throw node.Error(key, what + " " + Number(width_m) + " m wide: " + e.what());
    }
  }
}

}  // namespace

double Finite(const ConfigNode& node, const std::string& key) {
  return CheckFinite(node, key, node.Get<double>(key));
}

double Finite(const ConfigNode& node, const std::string& key, double default_value) {
  return CheckFinite(node, key, node.Get<double>(key, default_value));
}

double Positive(const ConfigNode& node, const std::string& key) {
  return CheckPositive(node, key, node.Get<double>(key));
}

double Positive(const ConfigNode& node, const std::string& key, double default_value) {
  return CheckPositive(node, key, node.Get<double>(key, default_value));
}

double NonNegative(const ConfigNode& node, const std::string& key, double default_value) {
  const double value = node.Get<double>(key, default_value);
  if (!(value >= 0) || !std::isfinite(value)) {
    throw node.Error(key, "must be >= 0, got " + Number(value));
  }
  return CheckFinite(node, key, value);
}

Eigen::Vector3f Color(const ConfigNode& node, const std::string& key,
                      const Eigen::Vector3f& default_value) {
  if (!node.Has(key)) {
    return default_value;
  }
  const std::vector<double> rgb = node.Get<std::vector<double>>(key);
  if (rgb.size() != 3) {
    throw node.Error(key, "expected [r, g, b] (3 numbers in [0, 1]), got " +
                              std::to_string(rgb.size()) + " values");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(rgb[i] >= 0 && rgb[i] <= 1)) {
      throw node.Error(key, "colour component " + std::to_string(i) + " is " + Number(rgb[i]) +
                                ", outside [0, 1] (colours are linear RGB in [0, 1], not 0..255)");
    }
  }
  return Eigen::Vector3d(rgb[0], rgb[1], rgb[2]).cast<float>();
}

std::vector<Eigen::Vector2d> Points(const ConfigNode& node, const std::string& key, bool closed) {
  const std::vector<double> flat = node.Get<std::vector<double>>(key);
  if (flat.size() % 2 != 0) {
    throw node.Error(key, "expected x, y pairs [x0, y0, x1, y1, ...], got an odd number (" +
                              std::to_string(flat.size()) + ") of values");
  }
  for (const double value : flat) CheckFinite(node, key, value);
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i + 1 < flat.size(); i += 2) {
    points.emplace_back(flat[i], flat[i + 1]);
  }
  try {
    ValidatePolyline(points, closed);
  } catch (const std::invalid_argument& e) {
    throw node.Error(key, std::string("polyline ") + e.what());
  }
  return points;
}

std::string Id(const ConfigNode& node) {
  std::string id = node.Get<std::string>("id");
  if (id.empty()) {
    throw node.Error("id", "must not be empty");
  }
  if (id == "ground") {
    throw node.Error("id", "'ground' is reserved for the ground plane");
  }
  return id;
}

void CheckMaterialDefined(const ConfigNode& node, const std::string& key, const std::string& name,
                          const MaterialSet& materials) {
  if (materials.count(name) != 0) {
    return;
  }
  std::vector<std::string> names;
  for (const auto& [defined, material] : materials) {
    names.push_back(defined);
  }
  throw node.Error(
      key, "material '" + name + "' is not defined; defined materials: " + JoinNames(names));
}

std::string MaterialRef(const ConfigNode& node, const std::string& default_name,
                        const MaterialSet* materials) {
  std::string name = node.Get<std::string>("material", default_name);
  if (materials != nullptr) {
    CheckMaterialDefined(node, "material", name, *materials);
  }
  return name;
}

Material MaterialFields(const ConfigNode& node, Material base) {
  base.base_color = Color(node, "base_color", base.base_color);
  base.pattern_color = Color(node, "pattern_color", base.pattern_color);
  base.pattern = PatternNamed(node, "pattern", base.pattern);
  base.pattern_scale_m = Positive(node, "pattern_scale_m", base.pattern_scale_m);
  base.pattern_contrast = node.GetInRange("pattern_contrast", 0.0, 1.0, base.pattern_contrast);
  base.reflectivity = node.GetInRange("reflectivity", 0.0, 1.0, base.reflectivity);
  base.emission = node.GetInRange("emission", 0.0, 1.0, base.emission);
  return base;
}

Road ParseRoad(const ConfigNode& node, const MaterialSet* materials) {
  Road road;
  road.id = Id(node);
  road.closed = node.Get<bool>("closed", road.closed);
  road.centerline = Points(node, "points", road.closed);
  road.lanes = node.Get<int>("lanes", road.lanes);
  if (road.lanes < 1) {
    throw node.Error("lanes", "must be >= 1, got " + std::to_string(road.lanes));
  }
  road.lane_width_m = Positive(node, "lane_width_m", road.lane_width_m);
  road.material = MaterialRef(node, road.material, materials);
  road.marking_material = node.Get<std::string>("marking_material", road.marking_material);
  if (materials != nullptr) {
    CheckMaterialDefined(node, "marking_material", road.marking_material, *materials);
  }
  road.marking_width_m = NonNegative(node, "marking_width_m", road.marking_width_m);
  if (road.marking_width_m >= road.lane_width_m) {
    throw node.Error("marking_width_m", "must be less than lane_width_m (" +
                                            Number(road.lane_width_m) + " m), got " +
                                            Number(road.marking_width_m));
  }
  road.dashed_center = node.Get<bool>("dashed_center", road.dashed_center);
  road.dash_length_m = Positive(node, "dash_length_m", road.dash_length_m);
  road.gap_length_m = Positive(node, "gap_length_m", road.gap_length_m);
  CheckOffsets(node, "points", road.centerline, road.closed, RoadWidth(road), "for a road");
  return road;
}

Intersection ParseIntersection(const ConfigNode& node, const MaterialSet* materials) {
  Intersection intersection;
  intersection.id = Id(node);
  const Pose2 pose = PoseFields(node);
  intersection.center = Eigen::Vector2d(pose.x, pose.y);
  intersection.yaw = pose.yaw;
  intersection.size_m = Positive(node, "size_m");
  intersection.material = MaterialRef(node, intersection.material, materials);
  return intersection;
}

StopLine ParseStopLine(const ConfigNode& node, const MaterialSet* materials) {
  StopLine stop_line;
  stop_line.id = Id(node);
  stop_line.road = node.Get<std::string>("road");
  stop_line.s_m = Finite(node, "s_m");
  if (stop_line.s_m < 0) {
    throw node.Error("s_m", "must be >= 0, got " + Number(stop_line.s_m));
  }
  stop_line.lanes = node.Get<std::vector<int>>("lanes", stop_line.lanes);
  std::set<int> seen;
  for (int lane : stop_line.lanes) {
    if (!seen.insert(lane).second) {
      throw node.Error("lanes", "lists lane " + std::to_string(lane) + " twice");
    }
  }
  stop_line.width_m = Positive(node, "width_m", stop_line.width_m);
  stop_line.material = MaterialRef(node, stop_line.material, materials);
  return stop_line;
}

Wall ParseWall(const ConfigNode& node, const MaterialSet* materials) {
  Wall wall;
  wall.id = Id(node);
  wall.closed = node.Get<bool>("closed", wall.closed);
  wall.polyline = Points(node, "points", wall.closed);
  wall.height_m = Positive(node, "height_m", wall.height_m);
  wall.thickness_m = Positive(node, "thickness_m", wall.thickness_m);
  wall.material = MaterialRef(node, wall.material, materials);
  CheckOffsets(node, "points", wall.polyline, wall.closed, wall.thickness_m, "for a wall");
  return wall;
}

Box ParseBox(const ConfigNode& node, const MaterialSet* materials) {
  Box box;
  box.id = Id(node);
  box.pose = PoseFields(node);
  const std::vector<double> size = node.Get<std::vector<double>>("size");
  if (size.size() != 3) {
    throw node.Error("size", "expected [length, width, height] (3 numbers, m), got " +
                                 std::to_string(size.size()) + " values");
  }
  static const char* const kAxes[] = {"length", "width", "height"};
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(size[i] > 0) || !std::isfinite(size[i]) || size[i] > kMaxMagnitude) {
      throw node.Error("size", std::string(kAxes[i]) + " must be in (0, " + Number(kMaxMagnitude) + "], got " +
                                   Number(size[i]));
    }
  }
  box.size = Eigen::Vector3d(size[0], size[1], size[2]);
  box.base_z_m = NonNegative(node, "base_z_m", box.base_z_m);
  box.material = MaterialRef(node, box.material, materials);
  return box;
}

Cylinder ParseCylinder(const ConfigNode& node, const MaterialSet* materials) {
  Cylinder cylinder;
  cylinder.id = Id(node);
  cylinder.center = Eigen::Vector2d(Finite(node, "x"), Finite(node, "y"));
  cylinder.radius_m = Positive(node, "radius_m");
  cylinder.height_m = Positive(node, "height_m");
  cylinder.material = MaterialRef(node, cylinder.material, materials);
  return cylinder;
}

Mesh ParseMesh(const ConfigNode& node, const std::string& base_dir, const MaterialSet* materials) {
  namespace fs = std::filesystem;
  Mesh mesh;
  mesh.id = Id(node);
  const std::string written = node.Get<std::string>("path");
  std::string extension = fs::path(written).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".obj") {
    throw node.Error("path", "'" + written + "' is not an OBJ file (expected a .obj path)");
  }
  fs::path resolved = written;
  if (resolved.is_relative()) {
    resolved = fs::path(base_dir) / resolved;
  }
  std::error_code error;
  if (!fs::is_regular_file(resolved, error)) {
    throw node.Error("path", "mesh file '" + resolved.string() + "' does not exist");
  }
  mesh.path = resolved.lexically_normal().string();
  mesh.pose = PoseFields(node);
  mesh.base_z_m = Finite(node, "base_z_m", mesh.base_z_m);
  mesh.scale = Positive(node, "scale", mesh.scale);
  mesh.material = MaterialRef(node, mesh.material, materials);
  return mesh;
}

TrafficLight ParseTrafficLight(const ConfigNode& node) {
  TrafficLight light;
  light.id = Id(node);
  light.pose = PoseFields(node);
  light.height_m = Positive(node, "height_m", light.height_m);
  light.stop_line = node.Get<std::string>("stop_line");
  light.offset_s = Finite(node, "offset_s", light.offset_s);
  const std::vector<ConfigNode> phases = node.ChildList("phases");
  if (phases.empty()) {
    throw node.Error("phases", "must list at least one phase");
  }
  for (const ConfigNode& phase_node : phases) {
    LightPhase phase;
    phase.state = StateNamed(phase_node, "state");
    phase.duration_s = Positive(phase_node, "duration_s");
    light.phases.push_back(phase);
  }
  return light;
}

void IdRegistry::Add(const ConfigNode& node, const std::string& id) {
  const auto [it, inserted] = where_.emplace(id, node.KeyPath("id"));
  if (!inserted) {
    throw node.Error("id", "duplicate object id '" + id + "', already used by '" + it->second +
                               "' (ids are unique across all kinds of objects)");
  }
}

std::string JoinNames(const std::vector<std::string>& names) {
  if (names.empty()) {
    return "(none)";
  }
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i == 0 ? "" : ", ") + names[i];
  }
  return out;
}

}  // namespace svr::world::parse
