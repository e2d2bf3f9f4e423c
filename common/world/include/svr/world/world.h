#pragma once

// The world description: what a track is made of, as plain data. Loaded from YAML
// (world_loader.h, format in docs/worlds.md); the physical stand-in is the same description
// with a Perturbation applied (perturbation.h). Nothing here knows which world is which.
//
// Frames: every coordinate is in the world frame W of its file (x east, y north, z up,
// metres); yaw is about +z, radians in code, degrees in files. A 2-D pose (x, y, yaw) of an
// object places its local frame O in W: p_W = X_W_O * p_O.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::world {

/// Numeric id of an object in rendered instance buffers and lidar returns. 0 is "nothing"
/// (sky, out of range); objects are numbered from 1 in the order the loader meets them.
using InstanceId = std::uint16_t;
inline constexpr InstanceId kNoInstance = 0;

enum class Pattern { kSolid, kChecker, kStripes, kNoise };

/// Surface appearance for the camera and reflectivity for the lidar.
struct Material {
  std::string name;
  Eigen::Vector3f base_color{0.5F, 0.5F, 0.5F};     ///< linear RGB in [0, 1]
  Eigen::Vector3f pattern_color{0.3F, 0.3F, 0.3F};  ///< second colour of checker/stripes/noise
  Pattern pattern = Pattern::kSolid;
  double pattern_scale_m = 0.1;  ///< period of the pattern on the surface, > 0
  double pattern_contrast = 1.0; ///< 0 = base colour only, 1 = full pattern_color mix
  double reflectivity = 0.5;     ///< lidar reflectivity in [0, 1]
  /// In [0, 1]: the share of its colour a surface shows whatever the light (a lamp); 0 = lit
  /// only by the sun and the ambient light.
  double emission = 0;
};

/// A planar pose in the world frame: X_W_O for an object frame O.
struct Pose2 {
  double x = 0;
  double y = 0;
  double yaw = 0;  ///< rad
  Eigen::Isometry3d ToIsometry() const;
};

/// A road: a centreline polyline with lanes either side. Lanes are numbered 0..lanes-1 from
/// the rightmost (relative to the centreline's direction) to the leftmost; with two lanes,
/// lane 0 runs along the centreline direction on its right side, as in right-hand traffic.
struct Road {
  std::string id;
  std::vector<Eigen::Vector2d> centerline;  ///< >= 2 points, metres
  bool closed = false;                      ///< the last point connects back to the first (a loop)
  int lanes = 2;                            ///< >= 1
  double lane_width_m = 0.45;               ///< > 0
  std::string material = "asphalt";
  std::string marking_material = "marking";
  double marking_width_m = 0.02;            ///< painted line width; 0 = no markings
  bool dashed_center = true;                ///< lines between lanes dashed, edges solid
  double dash_length_m = 0.15;
  double gap_length_m = 0.15;
  InstanceId instance = kNoInstance;        ///< assigned by the loader
};

/// A lane of a road, for agents, stop lines and routes to refer to.
struct LaneRef {
  std::string road;
  int lane = 0;
};

/// A paved square where roads meet; no lane markings are painted inside it.
struct Intersection {
  std::string id;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw = 0;       ///< rad, direction of the square's first side (0 = sides along x, y)
  double size_m = 1.0;  ///< side length, > 0
  std::string material = "asphalt";
  InstanceId instance = kNoInstance;
};

/// A painted line across some lanes of a road at arc length s_m along its centreline.
struct StopLine {
  std::string id;
  std::string road;
  double s_m = 0;        ///< >= 0, <= road length
  std::vector<int> lanes;  ///< lanes it crosses; empty = all
  double width_m = 0.04;
  std::string material = "marking";
  InstanceId instance = kNoInstance;
};

/// A wall or curb: a vertical extruded polyline.
struct Wall {
  std::string id;
  std::vector<Eigen::Vector2d> polyline;  ///< >= 2 points
  bool closed = false;
  double height_m = 0.3;     ///< > 0; a curb is a low wall (e.g. 0.03)
  double thickness_m = 0.05; ///< > 0
  std::string material = "wall";
  InstanceId instance = kNoInstance;
};

/// An axis-aligned box in its own frame, placed by pose; sits on the ground (z from 0 to size.z).
struct Box {
  std::string id;
  Pose2 pose;
  Eigen::Vector3d size{1, 1, 1};  ///< length (x), width (y), height (z), each > 0
  double base_z_m = 0;
  std::string material = "building";
  InstanceId instance = kNoInstance;
};

/// A vertical cylinder (tree trunk, pole) standing on the ground.
struct Cylinder {
  std::string id;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius_m = 0.05;  ///< > 0
  double height_m = 0.5;   ///< > 0
  std::string material = "pole";
  InstanceId instance = kNoInstance;
};

/// A triangle mesh from an OBJ file (path relative to the world file), placed by pose and scale.
struct Mesh {
  std::string id;
  std::string path;  ///< as loaded: resolved against the world file's directory
  Pose2 pose;
  double base_z_m = 0;
  double scale = 1.0;  ///< > 0
  std::string material = "building";
  InstanceId instance = kNoInstance;
};

enum class LightState { kRed, kYellow, kGreen };

struct LightPhase {
  LightState state = LightState::kRed;
  double duration_s = 1.0;  ///< > 0
};

/// A traffic light: a post with a lamp head, governing a stop line. Its state cycles through
/// `phases`, starting `offset_s` into the cycle at time 0.
struct TrafficLight {
  std::string id;
  Pose2 pose;                 ///< the head faces +x of this pose
  double height_m = 0.35;     ///< lamp height, > 0
  std::string stop_line;      ///< id of the StopLine it controls
  std::vector<LightPhase> phases;  ///< >= 1
  double offset_s = 0;
  InstanceId instance = kNoInstance;

  /// The state at time @p t_s (seconds since the scenario start).
  LightState StateAt(double t_s) const;
};

/// Sun and sky for the camera.
struct Lighting {
  double sun_azimuth_deg = 135;   ///< direction the light comes from, about +z from +x
  double sun_elevation_deg = 60;  ///< above the horizon, (0, 90]
  double ambient = 0.3;           ///< [0, 1]
  Eigen::Vector3f sky_color{0.6F, 0.75F, 0.95F};
};

/// Image effects of the camera that looks at this world, applied by the renderer after
/// shading. Identity (all defaults) for a twin; a perturbation sets them for the physical world.
struct CameraEffects {
  double noise_sigma = 0;    ///< std dev of additive Gaussian noise, in [0, 1] intensity units
  double blur_sigma_px = 0;  ///< Gaussian blur std dev in pixels, 0 = none
  double exposure_gain = 1;  ///< multiplies linear intensity, > 0
  double gamma = 1;          ///< output = intensity^(1/gamma), > 0
};

/// A whole track. Every object id is unique across all kinds.
struct World {
  std::string name;
  std::string source_path;  ///< the file it was loaded from ("" if built in code)
  std::map<std::string, Material> materials;
  std::string ground_material = "ground";
  double ground_size_m = 50;  ///< side of the square ground plane centred at ground_pose
  /// X_W_G: centre and orientation of the ground square (identity when loaded; a perturbation
  /// moves it with everything else). Ground patterns are laid out in this frame G.
  Pose2 ground_pose;
  InstanceId ground_instance = kNoInstance;
  Lighting lighting;
  std::vector<Road> roads;
  std::vector<Intersection> intersections;
  std::vector<StopLine> stop_lines;
  std::vector<Wall> walls;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Mesh> meshes;
  std::vector<TrafficLight> traffic_lights;

  /// X_physical_virtual of the perturbation that made this world, identity for a twin.
  /// The ground truth colocation is measured against.
  Eigen::Isometry3d X_physical_virtual = Eigen::Isometry3d::Identity();
  CameraEffects camera_effects;  ///< identity for a twin

  const Material& MaterialNamed(const std::string& name) const;  ///< throws std::out_of_range
  const Road* FindRoad(const std::string& id) const;             ///< nullptr if absent
  const StopLine* FindStopLine(const std::string& id) const;     ///< nullptr if absent
  /// The id string of an instance (for legends and logs), "" if unknown.
  std::string ObjectIdOf(InstanceId instance) const;
};

}  // namespace svr::world
