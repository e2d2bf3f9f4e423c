#pragma once

// Private to svr_sim: turning a World into a triangle soup with a material and an instance id
// per triangle. The layout is described in scene.h.

#include <array>
#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/sim/scene.h"
#include "svr/world/world.h"

namespace svr::sim::detail {

struct TriangleSoup {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<unsigned, 3>> triangles;
  std::vector<const world::Material*> material;  // per triangle
  std::vector<world::InstanceId> instance;       // per triangle
  std::vector<std::uint32_t> frame;              // per triangle, index into X_frame_world
  /// Texture frames: patterns are painted in the frame of the object a triangle belongs to
  /// (perturbation.h's object frames), so they move with it. Frame 0 is the world frame.
  std::vector<Eigen::Isometry3f> X_frame_world{Eigen::Isometry3f::Identity()};
  std::uint32_t current_frame = 0;  // given to the triangles added next

  /// Makes X_world_frame the texture frame of the triangles added next.
  void BeginFrame(const Eigen::Isometry3d& X_world_frame);

  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const world::Material* m, world::InstanceId id);
  /// a, b, c, d in order around the quad.
  void AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               const Eigen::Vector3d& d, const world::Material* m, world::InstanceId id);
};

/// A box spanning [-l/2, l/2] x [-w/2, w/2] x [0, h] in its frame, placed by X_world_box.
void AddBox(TriangleSoup& soup, const Eigen::Isometry3d& X_world_box, const Eigen::Vector3d& size,
            const world::Material* m, world::InstanceId id);

/// Unit geometric normal of every triangle ((b - a) x (c - a)).
std::vector<Eigen::Vector3f> FaceNormals(const TriangleSoup& soup);

/// Per triangle, the axis (0 x, 1 y, 2 z) of its texture frame closest to its normal: the
/// pattern is painted on the other two coordinates (a planar projection per face).
std::vector<std::uint8_t> TextureAxes(const TriangleSoup& soup,
                                      const std::vector<Eigen::Vector3f>& normals);

/// The lamps of the traffic lights, whose colours SetTime changes.
struct TrafficLamps {
  struct Light {
    world::TrafficLight light;
    std::array<world::Material*, 3> lamp{};  // red, yellow, green
  };
  std::vector<Light> lights;
};

/// Colour of a lamp when lit and when dark (linear RGB).
Eigen::Vector3f LampColor(world::LightState lamp, bool lit);

/// Sets every lamp material for time t_s.
void LightLamps(TrafficLamps& lamps, double t_s);

/// Triangulates the whole static world. Materials (copies of the world's, plus built-in lamp
/// and housing materials) are appended to @p materials, which the soup's pointers refer to.
/// Throws std::invalid_argument / std::runtime_error as Scene's constructor documents.
TriangleSoup Triangulate(const world::World& world, const SceneOptions& options,
                         std::deque<world::Material>& materials, TrafficLamps& lamps);

}  // namespace svr::sim::detail
