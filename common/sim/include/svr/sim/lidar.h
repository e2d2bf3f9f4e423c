#pragma once

// A ray-cast lidar: a fan of beams at fixed elevations swept through 360° once per
// revolution, each return with range noise, random dropout and an intensity from the hit
// material.
//
// Motion distortion: the vehicle moves during a sweep. Each column is cast from the lidar's
// pose at its own firing time, and its points are range x beam direction in that column's
// lidar frame — as measured. The scan presents them all as points in the lidar frame at the
// stamp (the scan start), as a spinning lidar's driver does, so a moving lidar's cloud is
// distorted: a wall ahead of a lidar approaching it at speed v appears v * t closer in the
// column fired at time offset t. Deskewing (with time_offset_s and the trajectory) is the
// consumer's job, as with real data.
//
// Frames: base B (the vehicle, placed by X_world_base), lidar L = B * X_base_lidar with
// x forward, z up (the spin axis). Column j fires at azimuth 360° * j / horizontal_samples,
// counter-clockwise about +z from +x, at time offset j / (horizontal_samples * rate_hz); all
// beams of a column fire together. Ring k is the beam at elevation Elevations()[k] (the
// presets order them from the lowest up, as Velodyne drivers number rings).
//
// Randomness: one std::mt19937_64 seeded with LidarConfig::seed draws a key per scan; the
// noise of a block of columns comes from a generator seeded by (key, block). A model's n-th
// scan is therefore the same bit for bit for the same seed, scene and poses, whatever the
// number of threads.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/geometry/lidar_point.h"
#include "svr/sim/scene.h"
#include "svr/world/world.h"

namespace svr::sim {

struct LidarConfig {
  // Beams. If elevations_deg is empty, `beams` elevations are spread evenly over
  // [min_elevation_deg, max_elevation_deg] (a single beam sits at min_elevation_deg).
  std::vector<double> elevations_deg;  ///< deg, one per ring, each in [-90, 90]
  int beams = 16;                      ///< >= 1, used when elevations_deg is empty
  double min_elevation_deg = -15;      ///< deg
  double max_elevation_deg = 15;       ///< deg, >= min_elevation_deg

  // Sweep.
  int horizontal_samples = 1800;  ///< columns per revolution, >= 1
  double rate_hz = 10;            ///< revolutions per second, > 0

  // Returns.
  double min_range_m = 0.5;            ///< m, >= 0; nearer surfaces block the beam, no return
  double max_range_m = 100;            ///< m, > min_range_m
  double range_noise_sigma_m = 0.015;  ///< m, >= 0, Gaussian along the beam
  double dropout_probability = 0;      ///< [0, 1), each return independently lost
  std::uint64_t seed = 1;

  /// Pose of the lidar frame L in the base frame B.
  Eigen::Isometry3d X_base_lidar = Eigen::Isometry3d::Identity();

  int threads = 0;  ///< threads casting rays; 0 = all cores. Results do not depend on it.

  /// A 16-beam spinning lidar like a Velodyne VLP-16: -15°..+15° every 2°, 1800 columns
  /// (0.2°) at 10 Hz, 0.5-100 m, 1.5 cm range noise.
  static LidarConfig Spinning16();

  /// A single-beam 2-D scanner like the LIMO's: elevation 0, 720 columns (0.5°) over 360° at
  /// 10 Hz, 0.1-8 m, 1 cm range noise.
  static LidarConfig Planar2D();

  /// The elevation of every ring, deg (elevations_deg, or the evenly spread beams).
  std::vector<double> Elevations() const;

  /// Throws std::invalid_argument naming the first offending field and its value.
  void Validate() const;
};

/// One revolution's returns.
struct LidarScanResult {
  double stamp_s = 0;  ///< the scan's start time; point time offsets are relative to it
  /// X_world_lidar at stamp_s: the frame the cloud is presented in (exact for a lidar at rest).
  Eigen::Isometry3d X_world_lidar = Eigen::Isometry3d::Identity();
  /// Returns only (no-hit, out-of-range and dropped rays are left out), column by column and
  /// ring by ring within a column. Positions as measured (see the motion note above).
  std::vector<svr::LidarPoint> points;
  /// Ground truth: instances[i] is the object points[i] hit.
  std::vector<world::InstanceId> instances;
  std::size_t rays_cast = 0;  ///< beams x columns
  std::size_t dropped = 0;    ///< returns lost to dropout
};

class LidarModel {
 public:
  /// The pose of the base at time t (seconds, same clock as scan_start_time_s).
  using PoseAt = std::function<Eigen::Isometry3d(double t_s)>;

  /// Throws std::invalid_argument from config.Validate().
  explicit LidarModel(LidarConfig config);
  ~LidarModel();
  LidarModel(LidarModel&&) noexcept;
  LidarModel& operator=(LidarModel&&) noexcept;

  /// One revolution starting at @p scan_start_time_s. @p X_world_base_at is called once per
  /// column, in column order, from the calling thread (it need not be thread-safe).
  /// Intensity is 255 * reflectivity * cos(incidence angle), in [0, 255].
  /// Advances the model's random stream: the next scan gets fresh noise.
  LidarScanResult Scan(const Scene& scene, const PoseAt& X_world_base_at, double scan_start_time_s);

  /// A scan from a base at rest at @p X_world_base.
  LidarScanResult Scan(const Scene& scene, const Eigen::Isometry3d& X_world_base,
                       double scan_start_time_s);

  /// Unit direction of ring @p ring in column @p column, in the lidar frame L.
  /// Precondition: 0 <= ring < rings, 0 <= column < horizontal_samples (debug-checked).
  Eigen::Vector3d BeamDirection(int ring, int column) const;

  /// Firing time of @p column relative to the scan start, s.
  double ColumnTimeOffset(int column) const;

  const LidarConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::sim
