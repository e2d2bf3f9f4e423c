#pragma once

// The ray-casting scene of the world engine: a World triangulated once into a bounding volume
// hierarchy (Embree, kept out of this header), plus dynamic agents — plain boxes, or the
// vehicle and pedestrian meshes of agent_mesh.h — moved by rigid transforms. Moving an agent
// changes only its instance transform and the small top-level hierarchy over the instances;
// the static geometry's hierarchy is built once, in the constructor, and never again.
//
// Frames: everything is in the world frame W of the World (x east, y north, z up, metres).
// An agent's frame A sits at the centre of its box's bottom face (the box spans
// [-l/2, l/2] x [-w/2, w/2] x [0, h] in A; a mesh lies inside it), X_world_agent places it.
//
// Triangulation (what the sensors see):
//   ground         a square of side ground_size_m centred at the origin, at z = 0
//   roads          the centreline offset by ± lanes * lane_width / 2 (mitred), at z = kRoadZ
//   intersections  axis-aligned squares at z = kIntersectionZ (markings stop at their edges)
//   lane markings  raised strips of marking_width_m at z = kMarkingZ: solid road edges and
//                  solid or dashed lines between lanes, each measured along its own line
//   stop lines     strips across the listed lanes at arc length s_m, at z = kMarkingZ
//   walls, curbs   the polyline offset by ± thickness / 2 (mitred), extruded to height_m
//   boxes          12 triangles; cylinders: n-gon prisms (SceneOptions::cylinder_sides)
//   traffic lights a square post up to the lamp height_m with a head box facing +x carrying
//                  red, yellow and green lamps (top to bottom), lit by SetTime
//   meshes         OBJ files (obj_reader.h), scaled, then placed by pose and base_z_m
//
// Thread safety: the const queries may run concurrently from any number of threads. AddAgent,
// SetAgentPose(s) and SetAgentVisible must not run concurrently with anything else.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/world/agent_appearance.h"
#include "svr/world/world.h"

namespace svr::sim {

/// Heights of the painted layers above the ground (z = 0). Each layer is a separate surface a
/// couple of millimetres above the one below, so a ray sees the top one without depth fighting
/// (float32 ray distances resolve ~1 µm at 10 m); a lidar sees roads 2 mm above the ground.
inline constexpr double kRoadZ = 0.002;          ///< m
inline constexpr double kIntersectionZ = 0.003;  ///< m
inline constexpr double kMarkingZ = 0.004;       ///< m, lane markings and stop lines

/// How the World is triangulated.
struct SceneOptions {
  int cylinder_sides = 16;  ///< sides of the prism standing in for a cylinder, >= 3

  /// Throws std::invalid_argument naming the field if a value is out of range.
  void Validate() const;
};

/// The nearest surface along a ray (single-ray query). Everything in the world frame.
struct Hit {
  double distance = 0;                                ///< m along the unit direction
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< p_world_hit
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, faces the ray's origin
  world::InstanceId instance = world::kNoInstance;
  const world::Material* material = nullptr;  ///< owned by the Scene, never null
};

/// One ray of a batch query, single precision as Embree traces it. World frame.
struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();      ///< p_world_origin
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  ///< unit
  float t_near = 0;                                      ///< m, nearer surfaces are ignored
  float t_far = std::numeric_limits<float>::infinity();  ///< m, farther surfaces are ignored
};

/// The result of one ray of a batch query.
struct RayHit {
  float distance = std::numeric_limits<float>::infinity();  ///< m; +inf: nothing was hit
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();        ///< unit, world, faces the ray
  /// Surface coordinates of the hit for the material's pattern, m: the hit point in the frame
  /// of the object it belongs to (the object frames of perturbation.h; the agent's frame A)
  /// without the coordinate along the axis closest to the face's normal. Patterns painted on
  /// them move with their object.
  Eigen::Vector2f texture_uv = Eigen::Vector2f::Zero();
  world::InstanceId instance = world::kNoInstance;
  const world::Material* material = nullptr;  ///< owned by the Scene; null when nothing was hit

  bool IsHit() const { return distance < std::numeric_limits<float>::infinity(); }
};

/// Names one dynamic agent of a Scene.
using AgentHandle = std::uint32_t;

class Scene {
 public:
  /// Triangulates @p world and builds the static hierarchy. Copies what it needs: @p world may
  /// be destroyed afterwards. OBJ paths are taken relative to the directory of
  /// world.source_path (or the working directory if that is empty).
  /// Throws std::invalid_argument naming the object and field for geometry it cannot
  /// triangulate (a road with fewer than 2 points, a size <= 0, an unknown material name,
  /// a stop line on an unknown road, a material with pattern_scale_m <= 0), std::runtime_error for an unreadable OBJ file
  /// (naming file and line) or an Embree failure; std::invalid_argument also for camera
  /// effects out of range (noise or blur < 0, exposure gain or gamma <= 0).
  explicit Scene(const world::World& world, const SceneOptions& options = {});
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  /// Adds a dynamic box of @p box_size (length x, width y, height z, each > 0) painted with
  /// @p material and reported as @p instance. Boxes of equal size share one hierarchy. The
  /// agent is invisible until its first SetAgentPose. Throws std::invalid_argument for a
  /// non-positive or non-finite size or a material whose pattern_scale_m is not > 0.
  AgentHandle AddAgent(const Eigen::Vector3d& box_size, const world::Material& material,
                       world::InstanceId instance);

  /// Adds a dynamic agent drawn as the mesh of @p appearance's kind and size (agent_mesh.h),
  /// each part painted with its material (AgentPartMaterials: the body with appearance.body,
  /// the rest from the livery), every part reported as @p instance. Agents of equal kind and
  /// size share one hierarchy, whatever their livery. Invisible until its first SetAgentPose.
  /// Throws std::invalid_argument for a non-positive or non-finite size, a livery out of
  /// range or a body material whose pattern_scale_m is not > 0.
  AgentHandle AddAgent(const world::AgentAppearance& appearance, world::InstanceId instance);

  /// Moves an agent (and makes it visible): updates its instance transform and recommits
  /// the top level only. Throws std::out_of_range for an unknown handle.
  void SetAgentPose(AgentHandle agent, const Eigen::Isometry3d& X_world_agent);

  /// Moves several agents with one top-level commit. Throws like SetAgentPose.
  void SetAgentPoses(const std::vector<std::pair<AgentHandle, Eigen::Isometry3d>>& poses);

  /// Hides or shows an agent, e.g. the ego vehicle while its own sensors render. Throws
  /// std::out_of_range for an unknown handle.
  void SetAgentVisible(AgentHandle agent, bool visible);

  /// Lights the traffic lamps for @p t_s (seconds since the scenario start): the lamp of each
  /// light's current phase shows its full colour, the other two a dim one. Changes only
  /// material colours, no geometry.
  void SetTime(double t_s);

  /// The agent's current pose X_world_agent (identity before its first SetAgentPose).
  const Eigen::Isometry3d& AgentPose(AgentHandle agent) const;

  /// The nearest surface along the ray from @p origin (p_world_origin) in @p direction (any
  /// non-zero length; normalised here) no farther than @p max_range metres; nullopt if none.
  /// Throws std::invalid_argument for a zero or non-finite direction.
  std::optional<Hit> Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                               double max_range) const;

  /// Whether any surface lies on the ray within (0, max_range] — a shadow or visibility test.
  /// Throws like Intersect.
  bool Occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                double max_range) const;

  /// Traces @p count rays (directions unit length — not checked) into @p hits, in packets.
  /// A ray Embree cannot trace (a NaN, or a coordinate beyond 1e18: a pose gone wild) misses.
  /// Single-threaded; call it from several threads on disjoint ranges for more throughput.
  void IntersectBatch(const Ray* rays, std::size_t count, RayHit* hits) const;

  /// Occlusion for @p count rays: @p occluded[i] = 1 if ray i hits anything in
  /// [t_near, t_far], else 0 (also for a ray that cannot be traced). Single-threaded like
  /// IntersectBatch.
  void OccludedBatch(const Ray* rays, std::size_t count, std::uint8_t* occluded) const;

  /// The World's lighting, copied at construction (for the camera).
  const world::Lighting& lighting() const;

  /// The World's camera effects, copied at construction (for the camera).
  const world::CameraEffects& camera_effects() const;

  /// Triangles in the static hierarchy (agents excluded).
  std::size_t StaticTriangleCount() const;

  /// Number of agents added so far.
  std::size_t AgentCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::sim
