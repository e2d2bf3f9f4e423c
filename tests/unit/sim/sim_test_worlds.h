#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

// Worlds built in code for the svr_sim tests (no loader): a few materials, a ground and
// whatever a test adds. Instance ids are set by hand, as the loader would.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/world/world.h"

namespace svr::sim::testing {

/// The message of the std::invalid_argument @p f throws; a test failure if it throws none.
template <class F>
std::string InvalidArgumentOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::invalid_argument";
  return "";
}

inline constexpr world::InstanceId kGroundId = 1;

inline world::Material MakeMaterial(const std::string& name, float gray, double reflectivity) {
  world::Material m;
  m.name = name;
  m.base_color = Eigen::Vector3f(gray, gray, gray);
  m.reflectivity = reflectivity;
  return m;
}

/// A 50 m ground (grey 0.5, reflectivity 0.3) with the materials the tests use.
inline world::World GroundWorld() {
  world::World w;
  w.name = "test";
  w.ground_size_m = 50;
  w.ground_instance = kGroundId;
  for (const auto& m : {MakeMaterial("ground", 0.5F, 0.3), MakeMaterial("asphalt", 0.2F, 0.1),
                        MakeMaterial("marking", 0.9F, 0.8), MakeMaterial("wall", 0.7F, 0.8),
                        MakeMaterial("building", 0.6F, 0.5), MakeMaterial("pole", 0.4F, 0.5)}) {
    w.materials[m.name] = m;
  }
  return w;
}

/// An axis-aligned box [x0, x1] x [y0, y1] x [0, height] as a world::Box.
inline world::Box MakeBox(const std::string& id, world::InstanceId instance, double x0, double x1,
                          double y0, double y1, double height,
                          const std::string& material = "building") {
  world::Box b;
  b.id = id;
  b.pose.x = 0.5 * (x0 + x1);
  b.pose.y = 0.5 * (y0 + y1);
  b.size = Eigen::Vector3d(x1 - x0, y1 - y0, height);
  b.material = material;
  b.instance = instance;
  return b;
}

/// GroundWorld enclosed by a closed square wall of inner half-side @p half_m, 5 m tall:
/// every ray from inside hits something.
inline world::World RoomWorld(double half_m, world::InstanceId wall_id = 2) {
  world::World w = GroundWorld();
  world::Wall wall;
  wall.id = "room";
  const double c = half_m + 0.05;  // centreline: thickness 0.1, inner face at half_m
  wall.polyline = {{-c, -c}, {c, -c}, {c, c}, {-c, c}};
  wall.closed = true;
  wall.height_m = 5;
  wall.thickness_m = 0.1;
  wall.material = "wall";
  wall.instance = wall_id;
  w.walls.push_back(wall);
  return w;
}

}  // namespace svr::sim::testing
