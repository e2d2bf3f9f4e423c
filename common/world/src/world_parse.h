#pragma once

// Internal: reading the object kinds of the world format from ConfigNodes. Shared by the
// world loader and the perturbation loader (whose `add:` section uses the same schema).
// Field-level checks happen here; cross-references (stop line -> road, ...) are the
// caller's. Every function throws svr::ConfigError via ConfigNode::Error.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/base/config.h"
#include "svr/world/world.h"

namespace svr::world::parse {

inline constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// Materials a reference may name; nullptr when they are not known yet (checked later).
using MaterialSet = std::map<std::string, Material>;

double Finite(const ConfigNode& node, const std::string& key);
double Finite(const ConfigNode& node, const std::string& key, double default_value);
/// Required / optional value that must be > 0 and finite.
double Positive(const ConfigNode& node, const std::string& key);
double Positive(const ConfigNode& node, const std::string& key, double default_value);
/// Optional value that must be >= 0 and finite.
double NonNegative(const ConfigNode& node, const std::string& key, double default_value);

/// An [r, g, b] list with each component in [0, 1].
Eigen::Vector3f Color(const ConfigNode& node, const std::string& key,
                      const Eigen::Vector3f& default_value);

/// A flat list [x0, y0, x1, y1, ...] of a valid polyline (road_geometry.h ValidatePolyline).
std::vector<Eigen::Vector2d> Points(const ConfigNode& node, const std::string& key, bool closed);

/// The required, non-empty `id` of an object; "ground" is reserved for the ground plane.
std::string Id(const ConfigNode& node);

/// The optional `material` key (default @p default_name), checked against @p materials
/// unless that is nullptr.
std::string MaterialRef(const ConfigNode& node, const std::string& default_name,
                        const MaterialSet* materials);

/// The fields of a material entry (all but `name`), starting from @p base.
Material MaterialFields(const ConfigNode& node, Material base);

/// Checks that @p name is a defined material; @p node and @p key locate the reference.
void CheckMaterialDefined(const ConfigNode& node, const std::string& key, const std::string& name,
                          const MaterialSet& materials);

Road ParseRoad(const ConfigNode& node, const MaterialSet* materials);
Intersection ParseIntersection(const ConfigNode& node, const MaterialSet* materials);
/// Field checks only: the road, s_m range and lane indices are checked by the caller.
StopLine ParseStopLine(const ConfigNode& node, const MaterialSet* materials);
Wall ParseWall(const ConfigNode& node, const MaterialSet* materials);
Box ParseBox(const ConfigNode& node, const MaterialSet* materials);
Cylinder ParseCylinder(const ConfigNode& node, const MaterialSet* materials);
/// @p base_dir resolves relative paths; the file must exist.
Mesh ParseMesh(const ConfigNode& node, const std::string& base_dir, const MaterialSet* materials);
/// Field checks only: the stop line is checked by the caller.
TrafficLight ParseTrafficLight(const ConfigNode& node);

/// Object ids seen so far, with where each was defined, for duplicate errors.
class IdRegistry {
 public:
  /// Records the `id` of @p node. @throws ConfigError if it was seen before.
  void Add(const ConfigNode& node, const std::string& id);
  bool Contains(const std::string& id) const { return where_.count(id) != 0; }

 private:
  std::map<std::string, std::string> where_;  // id -> key path of its definition
};

/// "a, b, c" (or "(none)") for messages listing what exists.
std::string JoinNames(const std::vector<std::string>& names);

}  // namespace svr::world::parse
