#pragma once

// The physical stand-in: the twin as built. A Perturbation says how reality differs from the
// twin (format: docs/worlds.md), ApplyPerturbation turns the twin into the physical world.
// Both worlds come from the same world file; only the perturbation tells them apart.
//
// Frames: the twin's coordinates are in V (the virtual world frame), the physical world's in
// P. X_physical_virtual maps the first to the second: p_P = X_physical_virtual * p_V. For an
// object frame O with pose X_V_O in the twin and per-object error Delta_O (in O), the
// physical pose is X_P_O = X_physical_virtual * X_V_O * Delta_O.
//
// The world model is planar (2-D poses on a horizontal ground at z = 0), so the rigid offset
// is planar too: x, y and yaw. z, roll and pitch are accepted in files for completeness but
// must be 0 — a tilted or raised ground cannot be baked into 2-D coordinates.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/world/world.h"

namespace svr::world {

/// An object of the twin built slightly differently: scaled about the origin of its own frame
/// O, then displaced by (dx, dy) and turned by dyaw in O: p_V' = X_V_O * Delta_O * (scale *
/// p_O). Object frames: the pose of a box, mesh or traffic light; the centre and yaw of an
/// intersection; the centre of a cylinder (axes parallel to V); the first vertex, x along the
/// first segment, of a road or wall. Stop lines follow their road and take no error.
struct ObjectError {
  std::string id;
  double dx_m = 0;
  double dy_m = 0;
  double dyaw = 0;   ///< rad (dyaw_deg in files); no effect on a cylinder
  double scale = 1;  ///< > 0: every length of the object; must be 1 for roads
};

/// A change of one material of the twin; absent fields keep the twin's value.
struct MaterialOverride {
  std::string name;
  std::optional<Eigen::Vector3f> base_color;
  std::optional<Eigen::Vector3f> pattern_color;
  std::optional<double> pattern_contrast;  ///< [0, 1]
  std::optional<double> reflectivity;      ///< [0, 1]
};

/// Lighting of the physical world; absent fields keep the twin's value. The azimuth, given or
/// kept, is in V and is turned by the offset's yaw like every other direction.
struct LightingOverride {
  std::optional<double> sun_azimuth_deg;
  std::optional<double> sun_elevation_deg;  ///< (0, 90]
  std::optional<double> ambient;            ///< [0, 1]
};

struct Perturbation {
  std::string source_path;  ///< the file it was loaded from; names it in error messages
  std::string world_name;   ///< the twin it is for; "" = any (ApplyPerturbation checks it)

  /// The calibration error colocation must find: p_P = X_physical_virtual * p_V. Planar.
  Eigen::Isometry3d X_physical_virtual = Eigen::Isometry3d::Identity();

  std::vector<ObjectError> object_errors;  ///< at most one per id
  std::vector<std::string> removed_ids;    ///< objects of the twin absent from the physical world
  /// Objects only in the physical world. Written in V like everything else in the file: the
  /// offset is applied to them too.
  std::vector<Box> added_boxes;
  std::vector<Cylinder> added_cylinders;
  std::vector<Wall> added_walls;

  /// Multiplies every material's pattern_contrast (result clamped to [0, 1]) before the
  /// material overrides, whose values are final.
  double texture_contrast = 1.0;
  std::vector<MaterialOverride> material_overrides;
  LightingOverride lighting;
  CameraEffects camera_effects;
};

/// The planar offset X_physical_virtual from x, y (m) and yaw (rad).
Eigen::Isometry3d PlanarOffset(double x_m, double y_m, double yaw_rad);

/// Reads and validates a perturbation file (field checks only; references to the twin's
/// objects and materials are checked by ApplyPerturbation).
/// @throws svr::ConfigError naming file, key path and reason for an unreadable file, an
///   unknown key, a missing field, an out-of-range value, a non-zero z/roll/pitch, an id
///   listed twice in object_errors, remove or add, or an id both removed and perturbed.
Perturbation LoadPerturbation(const std::string& path);

/// As LoadPerturbation, from text; @p origin names it in messages.
Perturbation LoadPerturbationFromString(const std::string& yaml, const std::string& origin);

/// The physical world: @p twin with removed objects dropped, the per-object errors applied
/// in each object's frame, added objects appended with instance ids after the twin's largest
/// (boxes, then cylinders, then walls, each in list order) so that objects present in both
/// worlds keep their instance ids, then the rigid offset baked into every coordinate (roads,
/// intersections, walls, boxes, cylinders, meshes, traffic lights, the ground square and the
/// sun azimuth; yaws add), and the appearance changes. Sets X_physical_virtual and
/// camera_effects.
/// @throws svr::ConfigError (naming the perturbation's file and key path) if the perturbation
///   is for another world, names an object or material the twin does not have, applies an
///   error to a stop line or a scale to a road, removes an object another one still refers
///   to (a road with stop lines, a stop line with a traffic light), adds an object whose id
///   the twin already uses or whose material it does not define, or is not planar.
World ApplyPerturbation(const World& twin, const Perturbation& perturbation);

/// LoadWorld(world_path) with LoadPerturbation(perturbation_path) applied.
/// @throws svr::ConfigError as the three functions.
World LoadPhysicalWorld(const std::string& world_path, const std::string& perturbation_path);

}  // namespace svr::world
