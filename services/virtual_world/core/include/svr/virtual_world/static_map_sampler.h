#pragma once

// A point cloud of the twin's static surfaces, for colocation's drift term (DESIGN.md, LIS:
// real points mapped into the virtual world must lie on its surfaces). The virtual world
// publishes it once, reliable + transient local.
//
// How: the Scene does not expose its triangles, and a map should hold what a lidar driving
// the roads can see, so the sampler casts rays. Viewpoints sit on every lane's travel path
// every viewpoint_spacing_m, viewpoint_height_m above the ground; from each, rays fan out on
// an azimuth x elevation grid whose angular step is density_m / nominal_range_m (so surfaces
// at the nominal range are hit about density_m apart, nearer ones more densely). Hits are
// thinned to one per cube of side density_m (the first hit in cast order). Above max_points,
// the cubes with the smallest hash of their integer coordinates are kept — a spatially
// uniform subset that is the same on every machine (splitmix64, no std:: distributions).
//
// Deterministic: the same World, Scene and config give the same points in the same order,
// whatever the thread count (viewpoints are traced in parallel, their hits merged in
// viewpoint order).

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "svr/sim/scene.h"
#include "svr/world/world.h"

namespace svr::virtual_world {

struct StaticMapConfig {
  double density_m = 0.02;            ///< m, > 0: side of the thinning cube, ~point spacing
  std::size_t max_points = 2'000'000;  ///< >= 1: cap on the cloud's size
  double viewpoint_spacing_m = 1.0;   ///< m, > 0, along each lane
  double viewpoint_height_m = 0.2;    ///< m, > 0, above the ground (a LIMO's lidar height)
  double nominal_range_m = 4.0;       ///< m, > 0: range at which rays are density_m apart
  double max_range_m = 15.0;          ///< m, > 0: farther surfaces are not sampled
  double min_elevation_deg = -60;     ///< deg, in [-90, 90)
  double max_elevation_deg = 40;      ///< deg, in (min_elevation_deg, 90]
  /// Upper bound on rays per viewpoint, >= 1: the angular step is widened to respect it.
  std::size_t max_rays_per_viewpoint = 400'000;
  int threads = 0;  ///< >= 0, threads tracing viewpoints; 0 = all cores. Results do not depend on it.

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

struct StaticMap {
  std::vector<Eigen::Vector3f> points;   ///< p_virtual_point, on a static surface
  std::vector<Eigen::Vector3f> normals;  ///< unit surface normal at each point, facing the viewpoint
  std::vector<world::InstanceId> instances;  ///< the object each point lies on
  std::size_t viewpoints = 0;
  std::size_t rays_cast = 0;
  std::size_t occupied_cells = 0;  ///< cubes hit before the cap
  bool capped = false;             ///< more than max_points cubes were hit
};

class StaticMapSampler {
 public:
  /// @throws std::invalid_argument from config.Validate().
  explicit StaticMapSampler(StaticMapConfig config);

  /// Samples @p scene (triangulated from @p world, whose roads give the viewpoints).
  /// Precondition: no agent of @p scene is visible (agents are invisible until first posed;
  /// otherwise hide them with Scene::SetAgentVisible) — the map is of static surfaces only.
  StaticMap Sample(const world::World& world, const sim::Scene& scene) const;

  /// The viewpoints Sample() uses, p_virtual_viewpoint.
  std::vector<Eigen::Vector3d> Viewpoints(const world::World& world) const;

  const StaticMapConfig& config() const { return config_; }

 private:
  StaticMapConfig config_;
};

}  // namespace svr::virtual_world
