#pragma once

// The baseline a user would assemble from existing parts instead of the drift term: plain
// LIO plus a periodic registration of the current scan against the twin's static map with
// PCL's GICP or NDT (as hdl_localization-style packages do), whose result replaces the
// virtual<-real transform. PCL stays inside map_alignment.cpp.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace svr::colocation {

struct MapAlignmentConfig {
  std::string method = "none";           ///< none | gicp | ndt
  double rate_hz = 2;                    ///< registrations per second, > 0
  double max_correspondence_m = 0.5;     ///< GICP correspondence distance
  double ndt_resolution_m = 0.5;         ///< NDT cell size
  int max_iterations = 30;
  double target_voxel_m = 0.05;          ///< the static map is thinned to this first
  double max_fitness_m2 = 0.01;          ///< a registration with a worse mean squared distance is refused

  bool enabled() const { return method != "none"; }
  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

struct MapAlignmentResult {
  bool accepted = false;
  Eigen::Isometry3d X_virtual_odom = Eigen::Isometry3d::Identity();
  double fitness_m2 = 0;  ///< mean squared distance of the aligned points to the map
  double wall_ms = 0;
};

class MapAlignment {
 public:
  /// @throws std::invalid_argument from config.Validate() or for method "none".
  explicit MapAlignment(const MapAlignmentConfig& config);
  ~MapAlignment();
  MapAlignment(MapAlignment&&) noexcept;
  MapAlignment& operator=(MapAlignment&&) noexcept;

  /// The twin's static map in V (replaces the previous target).
  void SetTarget(const std::vector<Eigen::Vector3d>& points_virtual);
  bool has_target() const;

  /// Registers @p points_odom (a scan in the real odometry frame) to the target starting from
  /// @p X_virtual_odom_guess. accepted = converged and fitness within max_fitness_m2.
  /// @throws std::logic_error without a target.
  MapAlignmentResult Align(const std::vector<Eigen::Vector3d>& points_odom,
                           const Eigen::Isometry3d& X_virtual_odom_guess) const;

  const MapAlignmentConfig& config() const { return config_; }

 private:
  struct Impl;
  MapAlignmentConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::colocation
