#include "svr/world/perturbation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "svr/base/config.h"
#include "svr/world/world_loader.h"
#include "world_parse.h"

namespace svr::world {

namespace {

constexpr double kPi = 3.14159265358979323846;

// An offset counts as planar if its rotation leaves +z alone and it does not move along z to
// within this much: 1e-9 (rad or m) is far below any calibration error and far above the
// rounding of a rotation matrix built from a yaw angle.
constexpr double kPlanarTolerance = 1e-9;

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

double WrapAngle(double rad) {
  double wrapped = std::remainder(rad, 2 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) {
    wrapped += 2 * kPi;
  }
  return wrapped;
}

// A 2-D rigid transform p -> R p + t, with R's yaw for adding to headings.
struct Rigid2 {
  Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  double yaw = 0;

  static Rigid2 FromYaw(const Eigen::Vector2d& translation, double yaw_rad) {
    Rigid2 out;
    out.R << std::cos(yaw_rad), -std::sin(yaw_rad), std::sin(yaw_rad), std::cos(yaw_rad);
    out.t = translation;
    out.yaw = yaw_rad;
    return out;
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return R * p + t; }
  Pose2 operator*(const Pose2& pose) const {
    const Eigen::Vector2d p = *this * Eigen::Vector2d(pose.x, pose.y);
    return Pose2{p.x(), p.y(), WrapAngle(pose.yaw + yaw)};
  }
};

// "<file>: key '<path>': <reason>", the ConfigNode format without a line number (the
// Perturbation no longer has its YAML).
ConfigError ErrorAt(const Perturbation& perturbation, const std::string& key_path,
                    const std::string& reason) {
  const std::string file =
      perturbation.source_path.empty() ? std::string("<perturbation>") : perturbation.source_path;
  return ConfigError(file + ": key '" + key_path + "': " + reason);
}

std::string Indexed(const std::string& list, std::size_t i) {
  return list + "[" + std::to_string(i) + "]";
}

// --- per-object errors, in the object's frame -------------------------------------------

Pose2 ApplyToPose(const Pose2& pose, const ObjectError& error) {
  // X_V_O * Delta_O: the displacement is expressed in O.
  const Rigid2 X_V_O = Rigid2::FromYaw({pose.x, pose.y}, pose.yaw);
  const Eigen::Vector2d p = X_V_O * Eigen::Vector2d(error.dx_m, error.dy_m);
  return Pose2{p.x(), p.y(), WrapAngle(pose.yaw + error.dyaw)};
}

// A polyline's frame: the first vertex, x along the first segment.
void ApplyToPolyline(std::vector<Eigen::Vector2d>& points, const ObjectError& error) {
  const Eigen::Vector2d origin = points.front();
  const Eigen::Vector2d first = points[1] - points[0];
  const Rigid2 X_V_O = Rigid2::FromYaw(origin, std::atan2(first.y(), first.x()));
  const Rigid2 Delta_O = Rigid2::FromYaw({error.dx_m, error.dy_m}, error.dyaw);
  const Eigen::Matrix2d R_O_V = X_V_O.R.transpose();
  for (Eigen::Vector2d& p_V : points) {
    const Eigen::Vector2d p_O = R_O_V * (p_V - origin);
    p_V = X_V_O * (Delta_O * (error.scale * p_O));
  }
}

// --- which objects the twin has ---------------------------------------------------------

enum class Kind { kRoad, kIntersection, kStopLine, kWall, kBox, kCylinder, kMesh, kLight };

std::map<std::string, Kind> KindsById(const World& world) {
  std::map<std::string, Kind> kinds;
  const auto add = [&kinds](const auto& objects, Kind kind) {
    for (const auto& object : objects) {
      kinds.emplace(object.id, kind);
    }
  };
  add(world.roads, Kind::kRoad);
  add(world.intersections, Kind::kIntersection);
  add(world.stop_lines, Kind::kStopLine);
  add(world.walls, Kind::kWall);
  add(world.boxes, Kind::kBox);
  add(world.cylinders, Kind::kCylinder);
  add(world.meshes, Kind::kMesh);
  add(world.traffic_lights, Kind::kLight);
  return kinds;
}

InstanceId MaxInstance(const World& world) {
  InstanceId max = world.ground_instance;
  const auto scan = [&max](const auto& objects) {
    for (const auto& object : objects) {
      max = std::max(max, object.instance);
    }
  };
  scan(world.roads);
  scan(world.intersections);
  scan(world.stop_lines);
  scan(world.walls);
  scan(world.boxes);
  scan(world.cylinders);
  scan(world.meshes);
  scan(world.traffic_lights);
  return max;
}

template <class T>
void RemoveIds(std::vector<T>& objects, const std::set<std::string>& removed) {
  objects.erase(std::remove_if(objects.begin(), objects.end(),
                               [&](const T& object) { return removed.count(object.id) != 0; }),
                objects.end());
}

std::string NoSuchObject(const std::string& id, const World& twin) {
  return "no object with id '" + id + "' in world '" + twin.name + "'";
}

// --- checks against the twin, before anything is changed --------------------------------

void CheckAgainstTwin(const World& twin, const Perturbation& p,
                      const std::map<std::string, Kind>& kinds) {
  if (!p.world_name.empty() && p.world_name != twin.name) {
    throw ErrorAt(
        p, "world",
        "this perturbation is for world '" + p.world_name + "', not for world '" + twin.name + "'");
  }
  const Eigen::Matrix3d& R = p.X_physical_virtual.linear();
  if (std::abs(R(2, 2) - 1) > kPlanarTolerance ||
      std::abs(p.X_physical_virtual.translation().z()) > kPlanarTolerance) {
    throw ErrorAt(p, "offset",
                  "the rigid offset must be planar (x, y, yaw): the world model "
                  "has a horizontal ground at z = 0");
  }
  for (std::size_t i = 0; i < p.object_errors.size(); ++i) {
    const ObjectError& error = p.object_errors[i];
    const auto kind = kinds.find(error.id);
    if (kind == kinds.end()) {
      throw ErrorAt(p, Indexed("object_errors", i) + ".id", NoSuchObject(error.id, twin));
    }
    if (kind->second == Kind::kStopLine) {
      throw ErrorAt(p, Indexed("object_errors", i) + ".id",
                    "'" + error.id +
                        "' is a stop line, which is placed along its road: "
                        "perturb the road instead");
    }
    if (kind->second == Kind::kRoad && error.scale != 1) {
      throw ErrorAt(p, Indexed("object_errors", i) + ".scale",
                    "'" + error.id +
                        "' is a road; roads take dx, dy and dyaw_deg only "
                        "(scaling would move its stop lines), got scale " +
                        Number(error.scale));
    }
  }
  const std::set<std::string> removed(p.removed_ids.begin(), p.removed_ids.end());
  for (std::size_t i = 0; i < p.removed_ids.size(); ++i) {
    if (kinds.count(p.removed_ids[i]) == 0) {
      throw ErrorAt(p, Indexed("remove", i), NoSuchObject(p.removed_ids[i], twin));
    }
  }
  const auto index_of_removed = [&p](const std::string& id) {
    return static_cast<std::size_t>(std::find(p.removed_ids.begin(), p.removed_ids.end(), id) -
                                    p.removed_ids.begin());
  };
  for (const StopLine& stop_line : twin.stop_lines) {
    if (removed.count(stop_line.road) != 0 && removed.count(stop_line.id) == 0) {
      throw ErrorAt(p, Indexed("remove", index_of_removed(stop_line.road)),
                    "road '" + stop_line.road + "' still has stop line '" + stop_line.id +
                        "'; remove it too");
    }
  }
  for (const TrafficLight& light : twin.traffic_lights) {
    if (removed.count(light.stop_line) != 0 && removed.count(light.id) == 0) {
      throw ErrorAt(p, Indexed("remove", index_of_removed(light.stop_line)),
                    "stop line '" + light.stop_line + "' still has traffic light '" + light.id +
                        "'; remove it too");
    }
  }
  std::set<std::string> added_ids;
  const auto check_added = [&](const auto& objects, const std::string& list) {
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const std::string path = "add." + Indexed(list, i);
      if (!added_ids.insert(objects[i].id).second) {
        throw ErrorAt(p, path + ".id", "id '" + objects[i].id + "' is added twice");
      }
      if (kinds.count(objects[i].id) != 0) {
        throw ErrorAt(p, path + ".id",
                      "id '" + objects[i].id + "' is already used by an object of world '" +
                          twin.name + "' (added objects need ids of their own)");
      }
      if (twin.materials.count(objects[i].material) == 0) {
        throw ErrorAt(
            p, path + ".material",
            "material '" + objects[i].material + "' is not defined in world '" + twin.name + "'");
      }
    }
  };
  check_added(p.added_boxes, "boxes");
  check_added(p.added_cylinders, "cylinders");
  check_added(p.added_walls, "walls");
  for (std::size_t i = 0; i < p.material_overrides.size(); ++i) {
    if (twin.materials.count(p.material_overrides[i].name) == 0) {
      throw ErrorAt(p, "appearance." + Indexed("materials", i) + ".name",
                    "material '" + p.material_overrides[i].name + "' is not defined in world '" +
                        twin.name + "'");
    }
  }
}

// --- baking --------------------------------------------------------------------------------

void ApplyObjectErrors(World& world, const std::vector<ObjectError>& errors) {
  for (const ObjectError& error : errors) {
    for (Road& road : world.roads) {
      if (road.id == error.id) {
        ApplyToPolyline(road.centerline, error);
      }
    }
    for (Intersection& intersection : world.intersections) {
      if (intersection.id == error.id) {
        const Pose2 pose = ApplyToPose(
            {intersection.center.x(), intersection.center.y(), intersection.yaw}, error);
        intersection.center = {pose.x, pose.y};
        intersection.yaw = pose.yaw;
        intersection.size_m *= error.scale;
      }
    }
    for (Wall& wall : world.walls) {
      if (wall.id == error.id) {
        ApplyToPolyline(wall.polyline, error);
        wall.height_m *= error.scale;
        wall.thickness_m *= error.scale;
      }
    }
    for (Box& box : world.boxes) {
      if (box.id == error.id) {
        box.pose = ApplyToPose(box.pose, error);
        box.size *= error.scale;
      }
    }
    for (Cylinder& cylinder : world.cylinders) {
      if (cylinder.id == error.id) {
        cylinder.center += Eigen::Vector2d(error.dx_m, error.dy_m);
        cylinder.radius_m *= error.scale;
        cylinder.height_m *= error.scale;
      }
    }
    for (Mesh& mesh : world.meshes) {
      if (mesh.id == error.id) {
        mesh.pose = ApplyToPose(mesh.pose, error);
        mesh.scale *= error.scale;
      }
    }
    for (TrafficLight& light : world.traffic_lights) {
      if (light.id == error.id) {
        light.pose = ApplyToPose(light.pose, error);
        light.height_m *= error.scale;
      }
    }
  }
}

void ApplyOffset(World& world, const Rigid2& X_P_V) {
  world.ground_pose = X_P_V * world.ground_pose;
  for (Road& road : world.roads) {
    for (Eigen::Vector2d& p : road.centerline) {
      p = X_P_V * p;
    }
  }
  for (Intersection& intersection : world.intersections) {
    intersection.center = X_P_V * intersection.center;
    intersection.yaw = WrapAngle(intersection.yaw + X_P_V.yaw);
  }
  // Stop lines are placed by arc length along their road, which the offset preserves.
  for (Wall& wall : world.walls) {
    for (Eigen::Vector2d& p : wall.polyline) {
      p = X_P_V * p;
    }
  }
  for (Box& box : world.boxes) {
    box.pose = X_P_V * box.pose;
  }
  for (Cylinder& cylinder : world.cylinders) {
    cylinder.center = X_P_V * cylinder.center;
  }
  for (Mesh& mesh : world.meshes) {
    mesh.pose = X_P_V * mesh.pose;
  }
  for (TrafficLight& light : world.traffic_lights) {
    light.pose = X_P_V * light.pose;
  }
}

void ApplyAppearance(World& world, const Perturbation& p, const Rigid2& X_P_V) {
  for (auto& [name, material] : world.materials) {
    material.pattern_contrast =
        std::clamp(material.pattern_contrast * p.texture_contrast, 0.0, 1.0);
  }
  for (const MaterialOverride& change : p.material_overrides) {
    Material& material = world.materials.at(change.name);
    material.base_color = change.base_color.value_or(material.base_color);
    material.pattern_color = change.pattern_color.value_or(material.pattern_color);
    material.pattern_contrast = change.pattern_contrast.value_or(material.pattern_contrast);
    material.reflectivity = change.reflectivity.value_or(material.reflectivity);
  }
  Lighting& lighting = world.lighting;
  // A direction in V like any other: in P it turns with the offset. Kept in [0, 360).
  const double azimuth_V_deg = p.lighting.sun_azimuth_deg.value_or(lighting.sun_azimuth_deg);
  double azimuth_P_deg = std::fmod(azimuth_V_deg + X_P_V.yaw * 180 / kPi, 360.0);
  if (azimuth_P_deg < 0) {
    azimuth_P_deg += 360.0;
  }
  lighting.sun_azimuth_deg = azimuth_P_deg;
  lighting.sun_elevation_deg = p.lighting.sun_elevation_deg.value_or(lighting.sun_elevation_deg);
  lighting.ambient = p.lighting.ambient.value_or(lighting.ambient);
  world.camera_effects = p.camera_effects;
}

// --- reading -----------------------------------------------------------------------------

void ReadOffset(const ConfigNode& root, Perturbation& p) {
  const std::optional<ConfigNode> offset = root.OptionalChild("offset");
  if (!offset) {
    return;
  }
  for (const char* key : {"z", "roll_deg", "pitch_deg"}) {
    const double value = parse::Finite(*offset, key, 0.0);
    if (value != 0) {
      throw offset->Error(key, std::string("must be 0, got ") + Number(value) +
                                   ": the world model is planar (2-D poses on a horizontal "
                                   "ground), so only x, y and yaw_deg can be baked into it");
    }
  }
  p.X_physical_virtual =
      PlanarOffset(parse::Finite(*offset, "x", 0.0), parse::Finite(*offset, "y", 0.0),
                   parse::Finite(*offset, "yaw_deg", 0.0) * parse::kDegToRad);
}

std::optional<double> OptionalInRange(const ConfigNode& node, const std::string& key, double lo,
                                      double hi) {
  if (!node.Has(key)) {
    return std::nullopt;
  }
  return node.GetInRange<double>(key, lo, hi);
}

std::optional<Eigen::Vector3f> OptionalColor(const ConfigNode& node, const std::string& key) {
  if (!node.Has(key)) {
    return std::nullopt;
  }
  return parse::Color(node, key, Eigen::Vector3f::Zero());
}

void ReadAppearance(const ConfigNode& root, Perturbation& p) {
  const std::optional<ConfigNode> appearance = root.OptionalChild("appearance");
  if (!appearance) {
    return;
  }
  p.texture_contrast = parse::NonNegative(*appearance, "texture_contrast", p.texture_contrast);
  if (appearance->Has("materials")) {
    std::set<std::string> seen;
    for (const ConfigNode& node : appearance->ChildList("materials")) {
      MaterialOverride change;
      change.name = node.Get<std::string>("name");
      if (!seen.insert(change.name).second) {
        throw node.Error("name", "material '" + change.name + "' is overridden twice");
      }
      change.base_color = OptionalColor(node, "base_color");
      change.pattern_color = OptionalColor(node, "pattern_color");
      change.pattern_contrast = OptionalInRange(node, "pattern_contrast", 0, 1);
      change.reflectivity = OptionalInRange(node, "reflectivity", 0, 1);
      p.material_overrides.push_back(std::move(change));
    }
  }
  if (const std::optional<ConfigNode> lighting = appearance->OptionalChild("lighting")) {
    if (lighting->Has("sun_azimuth_deg")) {
      p.lighting.sun_azimuth_deg = parse::Finite(*lighting, "sun_azimuth_deg");
    }
    p.lighting.sun_elevation_deg = OptionalInRange(*lighting, "sun_elevation_deg", 0, 90);
    if (p.lighting.sun_elevation_deg && !(*p.lighting.sun_elevation_deg > 0)) {
      throw lighting->Error("sun_elevation_deg", "must be in (0, 90], got 0");
    }
    p.lighting.ambient = OptionalInRange(*lighting, "ambient", 0, 1);
  }
  if (const std::optional<ConfigNode> camera = appearance->OptionalChild("camera")) {
    CameraEffects& effects = p.camera_effects;
    effects.noise_sigma = parse::NonNegative(*camera, "noise_sigma", effects.noise_sigma);
    effects.blur_sigma_px = parse::NonNegative(*camera, "blur_sigma_px", effects.blur_sigma_px);
    effects.exposure_gain = parse::Positive(*camera, "exposure_gain", effects.exposure_gain);
    effects.gamma = parse::Positive(*camera, "gamma", effects.gamma);
  }
}

Perturbation Load(const ConfigNode& root) {
  Perturbation p;
  p.source_path = root.Origin();
  p.world_name = root.Get<std::string>("world");
  if (p.world_name.empty()) {
    throw root.Error("world", "must name the world this perturbation is for");
  }
  (void)root.Get<std::string>("description", "");
  ReadOffset(root, p);

  // Each id may appear once across object_errors, remove and add.
  std::map<std::string, std::string> claimed;  // id -> key path that names it
  const auto claim = [&claimed](const ConfigNode& node, const std::string& key,
                                const std::string& id) {
    const auto [it, inserted] = claimed.emplace(id, node.KeyPath(key));
    if (!inserted) {
      throw node.Error(key, "object '" + id + "' is already named by '" + it->second +
                                "' (an object is perturbed, removed or added, once)");
    }
  };
  if (root.Has("object_errors")) {
    for (const ConfigNode& node : root.ChildList("object_errors")) {
      ObjectError error;
      error.id = node.Get<std::string>("id");
      claim(node, "id", error.id);
      error.dx_m = parse::Finite(node, "dx", 0.0);
      error.dy_m = parse::Finite(node, "dy", 0.0);
      error.dyaw = parse::Finite(node, "dyaw_deg", 0.0) * parse::kDegToRad;
      error.scale = parse::Positive(node, "scale", 1.0);
      p.object_errors.push_back(std::move(error));
    }
  }
  p.removed_ids = root.Get<std::vector<std::string>>("remove", {});
  for (std::size_t i = 0; i < p.removed_ids.size(); ++i) {
    const auto [it, inserted] = claimed.emplace(p.removed_ids[i], Indexed("remove", i));
    if (!inserted) {
      throw root.Error("remove", "object '" + p.removed_ids[i] + "' (element " + std::to_string(i) +
                                     ") is already named by '" + it->second +
                                     "' (an object is perturbed, removed or added, once)");
    }
  }
  if (const std::optional<ConfigNode> add = root.OptionalChild("add")) {
    const auto read = [&](const std::string& key, auto& out, auto&& parse_one) {
      if (!add->Has(key)) {
        return;
      }
      for (const ConfigNode& node : add->ChildList(key)) {
        auto object = parse_one(node);
        claim(node, "id", object.id);
        out.push_back(std::move(object));
      }
    };
    read("boxes", p.added_boxes, [](const ConfigNode& n) { return parse::ParseBox(n, nullptr); });
    read("cylinders", p.added_cylinders,
         [](const ConfigNode& n) { return parse::ParseCylinder(n, nullptr); });
    read("walls", p.added_walls, [](const ConfigNode& n) { return parse::ParseWall(n, nullptr); });
  }
  ReadAppearance(root, p);
  root.RejectUnknownKeys();
  return p;
}

}  // namespace

Eigen::Isometry3d PlanarOffset(double x_m, double y_m, double yaw_rad) {
  return Pose2{x_m, y_m, yaw_rad}.ToIsometry();
}

Perturbation LoadPerturbation(const std::string& path) { return Load(ConfigNode::LoadFile(path)); }

Perturbation LoadPerturbationFromString(const std::string& yaml, const std::string& origin) {
  return Load(ConfigNode::FromString(yaml, origin));
}

World ApplyPerturbation(const World& twin, const Perturbation& perturbation) {
  const std::map<std::string, Kind> kinds = KindsById(twin);
  CheckAgainstTwin(twin, perturbation, kinds);

  World world = twin;
  const std::set<std::string> removed(perturbation.removed_ids.begin(),
                                      perturbation.removed_ids.end());
  RemoveIds(world.roads, removed);
  RemoveIds(world.intersections, removed);
  RemoveIds(world.stop_lines, removed);
  RemoveIds(world.walls, removed);
  RemoveIds(world.boxes, removed);
  RemoveIds(world.cylinders, removed);
  RemoveIds(world.meshes, removed);
  RemoveIds(world.traffic_lights, removed);

  ApplyObjectErrors(world, perturbation.object_errors);

  // Objects only in the physical world, in V like the rest; ids after all of the twin's.
  InstanceId next = MaxInstance(twin);
  const auto append = [&](const auto& added, auto& out, const std::string& list) {
    for (std::size_t i = 0; i < added.size(); ++i) {
      if (next == std::numeric_limits<InstanceId>::max()) {
        throw ErrorAt(perturbation, "add." + Indexed(list, i), "too many objects for 16-bit ids");
      }
      out.push_back(added[i]);
      out.back().instance = ++next;
    }
  };
  append(perturbation.added_boxes, world.boxes, "boxes");
  append(perturbation.added_cylinders, world.cylinders, "cylinders");
  append(perturbation.added_walls, world.walls, "walls");

  const Eigen::Isometry3d& X = perturbation.X_physical_virtual;
  Rigid2 X_P_V;
  X_P_V.R = X.linear().topLeftCorner<2, 2>();
  X_P_V.t = X.translation().head<2>();
  X_P_V.yaw = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
  ApplyOffset(world, X_P_V);

  ApplyAppearance(world, perturbation, X_P_V);
  world.X_physical_virtual = X;
  return world;
}

World LoadPhysicalWorld(const std::string& world_path, const std::string& perturbation_path) {
  return ApplyPerturbation(LoadWorld(world_path), LoadPerturbation(perturbation_path));
}

}  // namespace svr::world
