#include "svr/world/world_loader.h"

#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "svr/world/road_geometry.h"
#include "world_parse.h"

namespace svr::world {

namespace {

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

Material MakeMaterial(const std::string& name, Eigen::Vector3f base, Pattern pattern,
                      Eigen::Vector3f pattern_color, double scale_m, double contrast,
                      double reflectivity) {
  Material material;
  material.name = name;
  material.base_color = std::move(base);
  material.pattern = pattern;
  material.pattern_color = std::move(pattern_color);
  material.pattern_scale_m = scale_m;
  material.pattern_contrast = contrast;
  material.reflectivity = reflectivity;
  return material;
}

// The top-level keys that hold lists of objects.
constexpr const char* kObjectSections[] = {"roads",  "intersections", "stop_lines",
                                           "walls",  "boxes",         "cylinders",
                                           "meshes", "traffic_lights"};

// Hands out instance ids: 1 for the ground, then one per object in file order.
class InstanceCounter {
 public:
  InstanceId Next(const ConfigNode& node) {
    if (next_ == std::numeric_limits<InstanceId>::max()) {
      throw node.Error("", "too many objects: instance ids are 16-bit, at most " +
                               std::to_string(std::numeric_limits<InstanceId>::max() - 1));
    }
    return next_++;
  }

 private:
  InstanceId next_ = 1;
};

template <class T, class Parse>
void ReadSection(const ConfigNode& root, const std::string& key, std::vector<T>& out,
                 parse::IdRegistry& ids, InstanceCounter& instances, Parse&& parse_one,
                 std::vector<ConfigNode>* nodes = nullptr) {
  for (const ConfigNode& node : root.ChildList(key)) {
    T object = parse_one(node);
    ids.Add(node, object.id);
    object.instance = instances.Next(node);
    out.push_back(std::move(object));
    if (nodes != nullptr) {
      nodes->push_back(node);
    }
  }
}

void ReadMaterials(const ConfigNode& root, World& world) {
  if (!root.Has("materials")) {
    return;
  }
  std::set<std::string> in_file;
  for (const ConfigNode& node : root.ChildList("materials")) {
    const std::string name = node.Get<std::string>("name");
    if (name.empty()) {
      throw node.Error("name", "must not be empty");
    }
    if (!in_file.insert(name).second) {
      throw node.Error("name", "material '" + name + "' is defined twice in this file");
    }
    // A built-in name starts from the built-in's values, a new one from Material's defaults.
    const auto built_in = world.materials.find(name);
    Material material = parse::MaterialFields(
        node, built_in != world.materials.end() ? built_in->second : Material{});
    material.name = name;
    world.materials[name] = std::move(material);
  }
}

void ReadGroundAndLighting(const ConfigNode& root, World& world) {
  if (const std::optional<ConfigNode> ground = root.OptionalChild("ground")) {
    world.ground_material = parse::MaterialRef(*ground, world.ground_material, &world.materials);
    world.ground_size_m = parse::Positive(*ground, "size_m", world.ground_size_m);
  }
  if (const std::optional<ConfigNode> lighting = root.OptionalChild("lighting")) {
    Lighting& out = world.lighting;
    out.sun_azimuth_deg = parse::Finite(*lighting, "sun_azimuth_deg", out.sun_azimuth_deg);
    out.sun_elevation_deg =
        lighting->GetInRange("sun_elevation_deg", 0.0, 90.0, out.sun_elevation_deg);
    if (!(out.sun_elevation_deg > 0)) {
      throw lighting->Error("sun_elevation_deg", "must be in (0, 90], got 0");
    }
    out.ambient = lighting->GetInRange("ambient", 0.0, 1.0, out.ambient);
    out.sky_color = parse::Color(*lighting, "sky_color", out.sky_color);
  }
}

std::vector<std::string> RoadIds(const World& world) {
  std::vector<std::string> ids;
  for (const Road& road : world.roads) {
    ids.push_back(road.id);
  }
  return ids;
}

void CheckStopLine(const ConfigNode& node, const StopLine& stop_line, const World& world) {
  const Road* road = world.FindRoad(stop_line.road);
  if (road == nullptr) {
    throw node.Error("road", "no road with id '" + stop_line.road +
                                 "'; roads: " + parse::JoinNames(RoadIds(world)));
  }
  const double length = RoadLength(*road);
  if (stop_line.s_m > length) {
    throw node.Error("s_m", "is " + Number(stop_line.s_m) + " m, beyond the end of road '" +
                                road->id + "' (length " + Number(length) + " m)");
  }
  for (int lane : stop_line.lanes) {
    if (lane < 0 || lane >= road->lanes) {
      throw node.Error("lanes", "lane " + std::to_string(lane) + " is out of range: road '" +
                                    road->id + "' has lanes 0.." + std::to_string(road->lanes - 1));
    }
  }
}

void CheckTrafficLight(const ConfigNode& node, const TrafficLight& light, const World& world) {
  if (world.FindStopLine(light.stop_line) != nullptr) {
    return;
  }
  std::vector<std::string> ids;
  for (const StopLine& stop_line : world.stop_lines) {
    ids.push_back(stop_line.id);
  }
  throw node.Error("stop_line", "no stop line with id '" + light.stop_line +
                                    "'; stop lines: " + parse::JoinNames(ids));
}

World Load(const ConfigNode& root) {
  World world;
  world.source_path = root.Origin();
  world.name = root.Get<std::string>("name");
  if (world.name.empty()) {
    throw root.Error("name", "must not be empty");
  }
  (void)root.Get<std::string>("description", "");  // for people reading the file
  world.materials = DefaultMaterials();
  ReadMaterials(root, world);
  ReadGroundAndLighting(root, world);

  InstanceCounter instances;
  world.ground_instance = instances.Next(root);
  const std::string base_dir = std::filesystem::path(root.Origin()).parent_path().string();
  const parse::MaterialSet* materials = &world.materials;
  parse::IdRegistry ids;
  std::vector<ConfigNode> stop_line_nodes;
  std::vector<ConfigNode> light_nodes;
  // Every section counts as known, present or not, so a misspelt one is reported with them.
  for (const char* section : kObjectSections) {
    (void)root.Has(section);
  }
  // Sections in file order, so instance ids count objects from the top of the file.
  for (const std::string& key : root.Keys()) {
    if (key == "roads") {
      ReadSection(root, key, world.roads, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseRoad(n, materials); });
    } else if (key == "intersections") {
      ReadSection(root, key, world.intersections, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseIntersection(n, materials); });
    } else if (key == "stop_lines") {
      ReadSection(
          root, key, world.stop_lines, ids, instances,
          [&](const ConfigNode& n) { return parse::ParseStopLine(n, materials); },
          &stop_line_nodes);
    } else if (key == "walls") {
      ReadSection(root, key, world.walls, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseWall(n, materials); });
    } else if (key == "boxes") {
      ReadSection(root, key, world.boxes, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseBox(n, materials); });
    } else if (key == "cylinders") {
      ReadSection(root, key, world.cylinders, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseCylinder(n, materials); });
    } else if (key == "meshes") {
      ReadSection(root, key, world.meshes, ids, instances,
                  [&](const ConfigNode& n) { return parse::ParseMesh(n, base_dir, materials); });
    } else if (key == "traffic_lights") {
      ReadSection(
          root, key, world.traffic_lights, ids, instances,
          [&](const ConfigNode& n) { return parse::ParseTrafficLight(n); }, &light_nodes);
    }
  }
  // Typos first: a misspelt key is a better explanation than what its absence causes.
  root.RejectUnknownKeys();
  for (std::size_t i = 0; i < world.stop_lines.size(); ++i) {
    CheckStopLine(stop_line_nodes[i], world.stop_lines[i], world);
  }
  for (std::size_t i = 0; i < world.traffic_lights.size(); ++i) {
    CheckTrafficLight(light_nodes[i], world.traffic_lights[i], world);
  }
  return world;
}

}  // namespace

std::map<std::string, Material> DefaultMaterials() {
  using V = Eigen::Vector3f;
  const Material list[] = {
      MakeMaterial("asphalt", V(0.12F, 0.12F, 0.13F), Pattern::kNoise, V(0.2F, 0.2F, 0.2F), 0.05,
                   0.5, 0.15),
      MakeMaterial("marking", V(0.92F, 0.92F, 0.88F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1,
                   0.0, 0.85),
      MakeMaterial("ground", V(0.45F, 0.43F, 0.40F), Pattern::kNoise, V(0.52F, 0.5F, 0.46F), 0.2,
                   0.4, 0.35),
      MakeMaterial("wall", V(0.85F, 0.84F, 0.80F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1, 0.0,
                   0.6),
      MakeMaterial("curb", V(0.85F, 0.85F, 0.82F), Pattern::kStripes, V(0.75F, 0.1F, 0.1F), 0.2,
                   1.0, 0.5),
      MakeMaterial("building", V(0.75F, 0.65F, 0.5F), Pattern::kStripes, V(0.25F, 0.3F, 0.35F),
                   0.15, 0.6, 0.5),
      MakeMaterial("pole", V(0.55F, 0.55F, 0.58F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1, 0.0,
                   0.6),
      MakeMaterial("grass", V(0.2F, 0.45F, 0.15F), Pattern::kNoise, V(0.14F, 0.34F, 0.1F), 0.1, 0.6,
                   0.3),
      MakeMaterial("bark", V(0.35F, 0.22F, 0.12F), Pattern::kNoise, V(0.25F, 0.15F, 0.08F), 0.03,
                   0.5, 0.3),
      MakeMaterial("foliage", V(0.15F, 0.4F, 0.12F), Pattern::kNoise, V(0.1F, 0.28F, 0.08F), 0.05,
                   0.7, 0.35),
      MakeMaterial("wood", V(0.6F, 0.42F, 0.25F), Pattern::kStripes, V(0.5F, 0.34F, 0.2F), 0.05,
                   0.5, 0.45),
      MakeMaterial("metal", V(0.6F, 0.62F, 0.65F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1, 0.0,
                   0.7),
      MakeMaterial("light_housing", V(0.1F, 0.1F, 0.1F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1,
                   0.0, 0.3),
      // Scripted agents of scenarios (common/scenario): vivid, so they stand out in images.
      MakeMaterial("agent_vehicle", V(0.8F, 0.15F, 0.1F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F), 0.1,
                   0.0, 0.7),
      MakeMaterial("agent_pedestrian", V(0.95F, 0.75F, 0.1F), Pattern::kSolid, V(0.3F, 0.3F, 0.3F),
                   0.1, 0.0, 0.5),
  };
  std::map<std::string, Material> out;
  for (const Material& material : list) {
    out.emplace(material.name, material);
  }
  return out;
}

World LoadWorld(const std::string& path) { return Load(ConfigNode::LoadFile(path)); }

World LoadWorldFromString(const std::string& yaml, const std::string& origin) {
  return Load(ConfigNode::FromString(yaml, origin));
}

LaneRef ReadLaneRef(const svr::ConfigNode& node, const World& world) {
  LaneRef ref;
  ref.road = node.Get<std::string>("road");
  ref.lane = node.Get<int>("lane");
  const Road* road = world.FindRoad(ref.road);
  if (road == nullptr) {
    throw node.Error("road", "no road with id '" + ref.road + "' in world '" + world.name +
                                 "'; roads: " + parse::JoinNames(RoadIds(world)));
  }
  if (ref.lane < 0 || ref.lane >= road->lanes) {
    throw node.Error("lane", "lane " + std::to_string(ref.lane) + " is out of range: road '" +
                                 road->id + "' has lanes 0.." + std::to_string(road->lanes - 1));
  }
  return ref;
}

}  // namespace svr::world
