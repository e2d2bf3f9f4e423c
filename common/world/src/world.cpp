#include "svr/world/world.h"

#include <cmath>
#include <stdexcept>

namespace svr::world {

Eigen::Isometry3d Pose2::ToIsometry() const {
  Eigen::Isometry3d X_W_O = Eigen::Isometry3d::Identity();
  X_W_O.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_W_O.translation() = Eigen::Vector3d(x, y, 0);
  return X_W_O;
}

LightState TrafficLight::StateAt(double t_s) const {
  double cycle_s = 0;
  for (const LightPhase& phase : phases) {
    cycle_s += phase.duration_s;
  }
  if (phases.empty() || !(cycle_s > 0)) {
    return LightState::kRed;  // not a valid light (the loader rejects it): fail safe
  }
  // Time into the cycle in [0, cycle); fmod keeps the sign of its argument.
  double t_cycle_s = std::fmod(t_s + offset_s, cycle_s);
  if (t_cycle_s < 0) {
    t_cycle_s += cycle_s;
  }
  for (const LightPhase& phase : phases) {
    if (t_cycle_s < phase.duration_s) {
      return phase.state;
    }
    t_cycle_s -= phase.duration_s;
  }
  return phases.back().state;  // rounding at the very end of the cycle
}

const Material& World::MaterialNamed(const std::string& material_name) const {
  const auto it = materials.find(material_name);
  if (it == materials.end()) {
    throw std::out_of_range("world '" + name + "' has no material '" + material_name + "'");
  }
  return it->second;
}

const Road* World::FindRoad(const std::string& id) const {
  for (const Road& road : roads) {
    if (road.id == id) {
      return &road;
    }
  }
  return nullptr;
}

const StopLine* World::FindStopLine(const std::string& id) const {
  for (const StopLine& stop_line : stop_lines) {
    if (stop_line.id == id) {
      return &stop_line;
    }
  }
  return nullptr;
}

namespace {

template <class T>
const T* WithInstance(const std::vector<T>& objects, InstanceId instance) {
  for (const T& object : objects) {
    if (object.instance == instance) {
      return &object;
    }
  }
  return nullptr;
}

}  // namespace

std::string World::ObjectIdOf(InstanceId instance) const {
  if (instance == kNoInstance) {
    return "";
  }
  if (instance == ground_instance) {
    return "ground";
  }
  std::string id;
  const auto find = [&](const auto& objects) {
    if (id.empty()) {
      if (const auto* object = WithInstance(objects, instance)) {
        id = object->id;
      }
    }
  };
  find(roads);
  find(intersections);
  find(stop_lines);
  find(walls);
  find(boxes);
  find(cylinders);
  find(meshes);
  find(traffic_lights);
  return id;
}

}  // namespace svr::world
