#pragma once

// Loading a World from its YAML description (format: docs/worlds.md). Every problem is a
// svr::ConfigError naming the file, the dotted key path with its line and the reason:
//
//   deploy/worlds/agx_indoor.yaml: key 'roads[0].lane_width_m' (line 14): must be > 0, got -0.45
//
// Instance ids: the ground is 1; every object then gets the next id in the order it appears
// in the file (top to bottom, whatever the order of the sections).

#include <map>
#include <string>

#include "svr/base/config.h"
#include "svr/world/world.h"

namespace svr::world {

/// The materials every world has before its own `materials:` section: asphalt, marking,
/// ground, wall, curb, building, pole, grass, bark, foliage, wood, metal, light_housing. A file may
/// override any of them (the entry starts from the built-in's values) or add new ones.
std::map<std::string, Material> DefaultMaterials();

/// Reads and validates the world file at @p path. Mesh paths are resolved against the
/// file's directory.
/// @throws svr::ConfigError if the file cannot be read, is not valid YAML, has an unknown key,
///   misses a required field, has an out-of-range value (negative or zero widths and sizes,
///   colours outside [0, 1], ...), a duplicate object id, a reference to a missing road,
///   stop line or material, a lane index out of range, or an invalid polyline (fewer than 2
///   points, a degenerate segment, a turn sharper than kMaxTurnAngleDeg, a corner too tight
///   for the road's width).
World LoadWorld(const std::string& path);

/// As LoadWorld, from the text @p yaml; @p origin names it in error messages and is the
/// world's source_path (mesh paths are resolved against its directory).
/// @throws svr::ConfigError as LoadWorld.
World LoadWorldFromString(const std::string& yaml, const std::string& origin);

/// Reads a lane reference `{road: <id>, lane: <index>}` from @p node (for scenario files)
/// and checks it against @p world.
/// @throws svr::ConfigError naming the key if `road` or `lane` is missing, the road does not
///   exist in the world, or the lane is not in [0, lanes).
LaneRef ReadLaneRef(const svr::ConfigNode& node, const World& world);

}  // namespace svr::world
