#pragma once

// The colocation pipeline around LisFilter: input checks, IMU initialisation from a static
// interval, scan de-skew with each point's time, voxel downsampling, the filter's local map,
// the virtual map (the twin's static surfaces and/or virtual scans), IMU-rate outputs and
// the status the service publishes. No DDS: the node converts messages into these calls.
//
// Frames: O the real odometry frame (defined at initialisation: origin at the IMU, z against
// gravity, yaw of the IMU), I the IMU, L the lidar (X_imu_lidar), B the base (X_base_imu),
// V the virtual world. T = X_virtual_odom is the virtual<-real transform, so
// X_virtual_base = T * X_odom_imu * X_imu_base.
//
// Time: IMU and lidar stamps are ns on one clock (lidar stamps shifted by
// lidar_time_offset_s first). A scan is processed once IMU data reaches its last point; the
// filter then sits at the scan's end and the readings after it are replayed for the outputs.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/colocation/lis_filter.h"
#include "svr/colocation/map_alignment.h"
#include "svr/colocation/nav_state.h"
#include "svr/colocation/voxel_map.h"
#include "svr/geometry/lidar_point.h"

namespace svr {
class ConfigNode;
}  // namespace svr

namespace svr::colocation {

enum class FilterStatus {
  kInitialising,  ///< waiting for a static IMU interval
  kTracking,      ///< lidar-inertial with the drift term
  kLioOnly,       ///< no virtual map (or the drift term is off): plain LIO, T held
  kLost,          ///< several scans in a row without enough effective points
};
const char* ToString(FilterStatus status);

struct ColocationConfig {
  ImuNoiseDensities imu;
  LisFilterConfig filter;
  bool drift_term = true;  ///< false: plain LIO, T stays at its initial value
  Eigen::Isometry3d X_imu_lidar = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_base_imu = Eigen::Isometry3d::Identity();
  double lidar_time_offset_s = 0;  ///< added to lidar stamps to get IMU time, |.| <= 1 s
  double gravity_m_s2 = 9.80665;

  // Points.
  double blind_radius_m = 0.15;  ///< points nearer the lidar than this are dropped
  double max_range_m = 30;
  double scan_voxel_m = 0.1;     ///< downsampling of each scan before the update

  // Maps.
  double real_map_voxel_m = 0.1;
  int real_map_points_per_voxel = 5;
  /// Voxels farther from the robot are forgotten (checked each time it has moved 5 % of this:
  /// forgetting walks the whole map).
  double real_map_radius_m = 15;
  /// The virtual map twice: coarse (reaching ~1.5 voxels, for the first alignment from the
  /// calibration) and fine (cheaper and sharper once T is known to a few cm).
  double virtual_map_voxel_m = 0.1;
  int virtual_map_points_per_voxel = 5;
  double coarse_virtual_map_voxel_m = 0.25;
  int coarse_virtual_map_points_per_voxel = 20;
  int alignment_iterations = 20;  ///< PAM iteration cap while aligning on the coarse map
  bool use_virtual_scans = false;  ///< also build the virtual map from virtual scans
  double virtual_scan_timeout_s = 1.0;  ///< no virtual scan for this long: LIO-only

  // Initialisation.
  double init_duration_s = 0.5;       ///< static interval length
  double init_max_accel_std = 0.2;    ///< m/s^2, per-axis std dev allowed in it
  double init_max_gyro = 0.05;        ///< rad/s, |mean gyro| allowed (then it is the bias)
  Eigen::Isometry3d initial_X_virtual_base = Eigen::Isometry3d::Identity();  ///< calibration
  /// Prior std dev of T: translation (x, y, z) m and rotation (roll, pitch, yaw) rad.
  Eigen::Vector3d initial_transform_sigma_translation = Eigen::Vector3d(0.5, 0.5, 0.05);
  Eigen::Vector3d initial_transform_sigma_rotation = Eigen::Vector3d(0.005, 0.005, 0.1);
  double initial_velocity_sigma = 0.05;  ///< m/s (the robot is at rest or the speed is given)

  // Robustness and rate.
  double max_imu_gap_s = 0.5;      ///< a longer gap re-initialises the filter (shorter ones are bridged)
  int lost_after_scans = 10;       ///< consecutive scans without effective points
  double scan_rate_limit_hz = 0;   ///< > 0: process at most this many scans per second
  /// Wheel speed forward plus zero sideways/vertical speed in each update (a car cannot slide).
  bool use_wheel_speed = true;
  Eigen::Vector3d wheel_speed_sigma = Eigen::Vector3d(0.03, 0.02, 0.02);  ///< m/s, in B
  double wheel_speed_max_age_s = 0.1;  ///< a sample farther from the scan end is not used
  /// The GICP/NDT baseline (needs drift_term false and the static map).
  MapAlignmentConfig map_alignment;

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
  /// Reads a `colocation:` mapping (keys as the fields; poses as {x, y, z, roll_deg,
  /// pitch_deg, yaw_deg}). @throws svr::ConfigError.
  static ColocationConfig FromConfig(const ConfigNode& node);
};

/// A pose output: the real and the virtual pose of the base.
struct PoseOutput {
  std::int64_t t_ns = 0;
  Eigen::Isometry3d X_odom_base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_virtual_base = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_odom = Eigen::Vector3d::Zero();     ///< m/s, of the base origin, in O
  Eigen::Vector3d v_virtual = Eigen::Vector3d::Zero();  ///< m/s, the same in V
  Eigen::Vector3d omega_base = Eigen::Vector3d::Zero(); ///< rad/s, in B
  bool corrected = false;  ///< at a scan update (otherwise propagated from the last one)
};

struct ScanReport {
  std::int64_t stamp_ns = 0;       ///< scan start (lidar clock)
  std::int64_t end_ns = 0;         ///< last point, IMU clock: the update time
  FilterStatus status = FilterStatus::kInitialising;
  std::string skipped;             ///< empty if processed, else why ("no effective points", ...)
  std::size_t input_points = 0;
  std::size_t valid_points = 0;    ///< after NaN, blind-radius and range filtering
  std::size_t downsampled_points = 0;
  LisUpdateReport update;
  bool map_aligned = false;        ///< the map-alignment baseline replaced T after this scan
  double wall_ms = 0;              ///< processing time of this scan
  std::optional<PoseOutput> pose;  ///< the corrected pose, if updated
};

/// ScanReport::skipped of a scan that came before the IMU initialisation finished.
inline constexpr char kSkippedInitialising[] = "initialising";

struct ColocationCounters {
  std::uint64_t imu = 0, imu_out_of_order = 0, imu_non_finite = 0, imu_gaps = 0;
  std::uint64_t scans = 0, scans_out_of_order = 0, scans_before_init = 0, scans_no_effective_points = 0,
                scans_rate_limited = 0, scans_without_imu = 0;
  std::uint64_t points_non_finite = 0, points_blind = 0, points_far = 0;
  std::uint64_t virtual_scans = 0, virtual_scans_rejected = 0;
  std::uint64_t reinitialisations = 0;
};

class Colocation {
 public:
  /// @throws std::invalid_argument from config.Validate().
  explicit Colocation(const ColocationConfig& config);

  /// The virtual maps built from the twin's static surfaces, ready to swap in (building takes
  /// a while for a large map: do it without blocking the sensor streams).
  struct StaticVirtualMap {
    VoxelHashMap fine;
    VoxelHashMap coarse;
    std::vector<Eigen::Vector3d> points;  // kept for the map-alignment baseline's target
  };
  static StaticVirtualMap BuildStaticVirtualMap(const ColocationConfig& config,
                                                const std::vector<Eigen::Vector3d>& points_virtual);
  /// The twin's static surfaces in V (the virtual world's static map). Replaces the previous.
  void SetStaticVirtualMap(const std::vector<Eigen::Vector3d>& points_virtual);
  void SetStaticVirtualMap(StaticVirtualMap map);
  /// A virtual scan rendered at @p X_virtual_lidar (its stamp's pose); points as measured in
  /// the virtual lidar frame. Used for the virtual map if use_virtual_scans. Returns false
  /// (and counts) if rejected: not finite or out of order.
  bool AddVirtualScan(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_lidar,
                      const std::vector<LidarPoint>& points);

  /// The robot's forward speed at @p t_ns (wheel odometry): the initial velocity, and, with
  /// use_wheel_speed, a body-velocity measurement in each scan update (non-finite: ignored).
  void AddWheelSpeed(std::int64_t t_ns, double speed_mps);

  /// One IMU reading. Returns the propagated pose at its time once initialised (nullopt
  /// while initialising or for a dropped reading), and processes waiting scans it completes
  /// (their reports go to TakeScanReports()).
  std::optional<PoseOutput> AddImu(const ImuReading& reading);
  /// One lidar scan (stamp = scan start, point times relative to it). Processed when IMU data
  /// covers its last point. Bad points are dropped and counted.
  void AddScan(std::int64_t stamp_ns, const std::vector<LidarPoint>& points);
  /// The reports of scans processed (or skipped) since the last call, in order.
  std::vector<ScanReport> TakeScanReports();

  FilterStatus status() const { return status_; }
  const ColocationCounters& counters() const { return counters_; }
  /// Why the filter last re-initialised ("" if never), for the log.
  const std::string& last_reinitialisation() const { return last_reinitialisation_; }
  const ColocationConfig& config() const { return config_; }
  /// The latest output (propagated); nullopt before initialisation.
  std::optional<PoseOutput> LatestPose() const;
  const LisFilter& filter() const { return filter_; }
  const VoxelHashMap& real_map() const { return real_map_; }
  const VoxelHashMap& virtual_map() const { return virtual_map_; }
  /// The last processed scan after de-skew and downsampling, in O (empty before one).
  const std::vector<Eigen::Vector3d>& last_scan_odom() const { return last_scan_odom_; }
  /// The raw points (lidar frame, as measured) of a recent scan by its stamp, for VR matching.
  const std::vector<LidarPoint>* RecentScan(std::int64_t stamp_ns) const;

 private:
  struct PendingScan {
    std::int64_t stamp_ns;  // lidar clock
    std::int64_t start_ns;  // IMU clock
    std::int64_t end_ns;    // IMU clock, last point
    std::vector<LidarPoint> points;
  };
  struct TimedPose {
    std::int64_t t_ns;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };

  void TryInitialise();
  void ProcessReadyScans();
  ScanReport ProcessScan(PendingScan& scan);
  /// The scan's valid points (finite, outside the blind radius, within range) in I at the
  /// scan end, each column moved by the pose it fired from. Counts the dropped ones.
  std::vector<Eigen::Vector3d> DeskewToScanEnd(const PendingScan& scan);
  /// The wheel speed nearest @p t_ns as a body velocity in I, if recent enough and enabled.
  std::optional<BodyVelocity> WheelVelocityAt(std::int64_t t_ns) const;
  /// Switches between the coarse and the fine virtual map after an update.
  void UpdateAlignmentPhase(const LisUpdateReport& update);
  /// Adds the updated scan to the real map (pruned as the robot moves) and, when due, aligns
  /// it to the static map (the GICP/NDT baseline).
  void AddScanToMaps(const std::vector<Eigen::Vector3d>& downsampled, std::int64_t end_ns, ScanReport& report);
  void AdvanceFilterTo(std::int64_t t_ns);
  void RebuildOutput();
  PoseOutput MakeOutput(const LisFilter& filter, bool corrected) const;
  Eigen::Isometry3d OdomImuAt(std::int64_t t_ns) const;
  bool VirtualMapUsable() const;
  void Reinitialise(const std::string& why);

  ColocationConfig config_;
  FilterStatus status_ = FilterStatus::kInitialising;
  ColocationCounters counters_;
  LisFilter filter_;   // at its last update (or the last reading it was advanced through)
  LisFilter output_;   // filter_ propagated through the readings after it
  VoxelHashMap real_map_;
  std::optional<Eigen::Vector3d> real_map_pruned_at_;  // where far voxels were last forgotten
  VoxelHashMap virtual_map_;
  VoxelHashMap coarse_virtual_map_;
  bool aligned_ = false;  // T converged on the coarse map: the fine one is used
  bool have_static_map_ = false;
  std::optional<std::int64_t> last_virtual_scan_ns_;

  std::deque<ImuReading> init_window_;
  std::deque<ImuReading> imu_buffer_;  // readings after filter_.time()
  std::optional<std::int64_t> last_imu_ns_;
  std::optional<std::int64_t> last_scan_stamp_ns_;
  std::optional<std::int64_t> last_processed_stamp_ns_;
  std::optional<double> speed_hint_;
  std::deque<std::pair<std::int64_t, double>> wheel_speeds_;
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Isometry3d> last_virtual_base_;  // for continuity across re-initialisation
  std::deque<PendingScan> pending_;
  std::deque<TimedPose> trajectory_;  // prior poses of I in O, for de-skew
  std::deque<std::pair<std::int64_t, std::vector<LidarPoint>>> recent_scans_;
  std::vector<ScanReport> reports_;
  int scans_without_update_ = 0;
  std::string last_reinitialisation_;
  std::unique_ptr<MapAlignment> alignment_;
  std::optional<std::int64_t> last_alignment_ns_;
  std::vector<Eigen::Vector3d> last_scan_odom_;
};

}  // namespace svr::colocation
