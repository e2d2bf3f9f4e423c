#pragma once

// Procedural meshes of a scenario's agents: a small car and a person, built from convex solids
// (boxes, tapered prisms, an ellipsoid head) whose triangles each belong to a part — body,
// windows, wheels, lights, skin... — so the camera paints each part with its own material.
// No Embree here: Scene (scene.h) turns the mesh into a ray-casting shape.
//
// Frame: the agent's frame A, x forward (its heading), y left, z up, at the centre of the
// bottom face of the agent's size box; the whole mesh lies in [-l/2, l/2] x [-w/2, w/2] x
// [0, h] for size (l, w, h), so footprints, collisions and lidar extents stay the box's.
//
// Vehicle (proportions of the box; the wheel radius r = min(0.17 l, 0.24 h, 0.3 w)):
//   four wheels of radius r on the ground at x = ±0.3 l, their outer faces at y = ±w/2, each
//   a 12-sided prism (tyre) with a hub cap (rim); a lower body from 0.45 r up to the belt line
//   at 0.58 h, 3 % of the length short of either end; a cabin from the belt line to the roof at
//   h, tapering towards the roof, with a windscreen, a rear window and a side window each
//   inset in its face; bumpers, a grille, two head lights (front, +x) and two tail lights
//   (back) standing proud of the body's ends and reaching x = ±l/2.
// Pedestrian (facing +x; drawn at human proportions within the box: shoulders
// min(w, 0.27 h) wide, min(l, 0.16 h) deep): shoes, two legs (trousers) up to 0.49 h, a
// torso to 0.82 h, two arms down to the hands at 0.39 h, a neck and an ellipsoid head (skin,
// hair on top and at the back) reaching h.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "svr/world/agent_appearance.h"
#include "svr/world/world.h"

namespace svr::sim {

/// The part a triangle of an agent mesh belongs to; each has its own material
/// (AgentPartMaterials).
enum class AgentPart : std::uint8_t {
  kBody,       ///< vehicle lower body, pillars, roof; pedestrian torso and arms
  kTrim,       ///< vehicle bumpers and grille; pedestrian trousers
  kWindow,     ///< vehicle glass
  kTyre,       ///< vehicle wheels' rubber
  kRim,        ///< vehicle wheels' hub caps
  kHeadLight,  ///< vehicle, at the front (+x)
  kTailLight,  ///< vehicle, at the back (-x)
  kSkin,       ///< pedestrian face, neck and hands
  kHair,       ///< pedestrian
  kShoe,       ///< pedestrian
};
inline constexpr std::size_t kAgentPartCount = 10;

/// "body", "trim", "window", "tyre", "rim", "head_light", "tail_light", "skin", "hair", "shoe".
const char* ToString(AgentPart part);

/// The parts a mesh of @p kind has, each with at least one triangle.
const std::vector<AgentPart>& PartsOf(world::AgentKind kind);

/// An agent's triangle soup in its frame A. Every triangle is counter-clockwise seen from
/// outside its solid, so (b - a) x (c - a) points outwards.
struct AgentMesh {
  std::vector<Eigen::Vector3f> vertices;           ///< p_agent_vertex, m
  std::vector<std::array<unsigned, 3>> triangles;  ///< indices into vertices
  std::vector<AgentPart> part;                     ///< per triangle
  /// Per triangle: which solid it bounds. Each solid (a wheel, the cabin, a leg...) is closed
  /// and convex; solids may overlap one another.
  std::vector<std::uint16_t> solid;
};

/// The mesh of an agent of @p kind filling a box of @p size (length x, width y, height z).
/// @throws std::invalid_argument if a component of @p size is not finite and > 0.
AgentMesh BuildAgentMesh(world::AgentKind kind, const Eigen::Vector3d& size);

/// The material of every part, indexed by AgentPart: kBody is @p appearance.body (its name,
/// pattern and reflectivity too); trim, skin and hair take their colours from the livery; glass,
/// rubber, rims, lamps and shoes are the same for every agent. Parts other than the body are
/// named "<body name>/<part>" and solid; the lamps have emission 0.8 (they look lit).
/// @throws std::invalid_argument if appearance.livery is not an index into Liveries(kind).
std::array<world::Material, kAgentPartCount> AgentPartMaterials(
    const world::AgentAppearance& appearance);

}  // namespace svr::sim
