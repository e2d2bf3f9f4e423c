#include "svr/colocation/colocation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::colocation {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::size_t kMaxPendingScans = 5;
constexpr std::size_t kRecentScans = 10;
constexpr std::int64_t kTrajectoryKeepNs = 2 * kNsPerS;
// Without scans the filter still follows the IMU, this far behind the newest reading.
constexpr std::int64_t kMaxFilterLagNs = kNsPerS;
// The coarse map's alignment has converged onto the surfaces when the drift term's mean
// residual is below this (the fine map's voxel is 5 cm by default).
constexpr double kAlignedMeanResidualM = 0.03;
// Far voxels of the real map are forgotten after the robot moved this share of the radius.
constexpr double kPruneAfterRadiusFraction = 0.05;

std::int64_t ToNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("colocation config: " + what);
}

bool IsRigid(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  return X.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
         std::abs(R.determinant() - 1) < 1e-6;
}

}  // namespace

const char* ToString(FilterStatus status) {
  switch (status) {
    case FilterStatus::kInitialising:
      return "initialising";
    case FilterStatus::kTracking:
      return "tracking";
    case FilterStatus::kLioOnly:
      return "lio_only";
    case FilterStatus::kLost:
      return "lost";
  }
  return "unknown";
}

void ColocationConfig::Validate() const {
  imu.Validate();
  filter.Validate();
  Require(IsRigid(X_imu_lidar), "X_imu_lidar must be a finite rigid transform");
  Require(IsRigid(X_base_imu), "X_base_imu must be a finite rigid transform");
  Require(IsRigid(initial_X_virtual_base), "initial_X_virtual_base must be a finite rigid transform");
  Require(std::isfinite(lidar_time_offset_s) && std::abs(lidar_time_offset_s) <= 1.0,
          "lidar_time_offset_s must be within [-1, 1] s, got " + std::to_string(lidar_time_offset_s));
  Require(std::isfinite(gravity_m_s2) && gravity_m_s2 > 9 && gravity_m_s2 < 10.5,
          "gravity_m_s2 must be in (9, 10.5), got " + std::to_string(gravity_m_s2));
  Require(std::isfinite(blind_radius_m) && blind_radius_m >= 0, "blind_radius_m must be >= 0");
  Require(std::isfinite(max_range_m) && max_range_m > blind_radius_m, "max_range_m must exceed blind_radius_m");
  Require(std::isfinite(scan_voxel_m) && scan_voxel_m > 0, "scan_voxel_m must be > 0");
  Require(std::isfinite(real_map_voxel_m) && real_map_voxel_m > 0, "real_map_voxel_m must be > 0");
  Require(real_map_points_per_voxel >= 1, "real_map_points_per_voxel must be >= 1");
  Require(std::isfinite(real_map_radius_m) && real_map_radius_m > 0, "real_map_radius_m must be > 0");
  Require(std::isfinite(virtual_map_voxel_m) && virtual_map_voxel_m > 0, "virtual_map_voxel_m must be > 0");
  Require(virtual_map_points_per_voxel >= 1, "virtual_map_points_per_voxel must be >= 1");
  Require(std::isfinite(coarse_virtual_map_voxel_m) && coarse_virtual_map_voxel_m > 0,
          "coarse_virtual_map_voxel_m must be > 0");
  Require(coarse_virtual_map_points_per_voxel >= 1, "coarse_virtual_map_points_per_voxel must be >= 1");
  Require(alignment_iterations >= 1, "alignment_iterations must be >= 1");
  Require(std::isfinite(virtual_scan_timeout_s) && virtual_scan_timeout_s > 0, "virtual_scan_timeout_s must be > 0");
  Require(std::isfinite(init_duration_s) && init_duration_s >= 0.05 && init_duration_s <= 10,
          "init_duration_s must be in [0.05, 10] s");
  Require(std::isfinite(init_max_accel_std) && init_max_accel_std > 0, "init_max_accel_std must be > 0");
  Require(std::isfinite(init_max_gyro) && init_max_gyro > 0, "init_max_gyro must be > 0");
  Require(initial_transform_sigma_translation.allFinite() && (initial_transform_sigma_translation.array() > 0).all(),
          "initial_transform_sigma translation entries must be > 0");
  Require(initial_transform_sigma_rotation.allFinite() && (initial_transform_sigma_rotation.array() > 0).all(),
          "initial_transform_sigma rotation entries must be > 0");
  Require(std::isfinite(initial_velocity_sigma) && initial_velocity_sigma > 0, "initial_velocity_sigma must be > 0");
  Require(std::isfinite(max_imu_gap_s) && max_imu_gap_s > 0, "max_imu_gap_s must be > 0");
  Require(lost_after_scans >= 1, "lost_after_scans must be >= 1");
  Require(std::isfinite(scan_rate_limit_hz) && scan_rate_limit_hz >= 0, "scan_rate_limit_hz must be >= 0");
  Require(wheel_speed_sigma.allFinite() && (wheel_speed_sigma.array() > 0).all(), "wheel_speed_sigma entries must be > 0");
  Require(std::isfinite(wheel_speed_max_age_s) && wheel_speed_max_age_s > 0, "wheel_speed_max_age_s must be > 0");
  map_alignment.Validate();
  Require(!(map_alignment.enabled() && drift_term),
          "map_alignment replaces the drift term: set drift_term to false to run it");
}

Colocation::Colocation(const ColocationConfig& config)
    : config_(config),
      filter_(config.filter, config.imu),
      output_(config.filter, config.imu),
      real_map_(config.real_map_voxel_m, config.real_map_points_per_voxel),
      virtual_map_(config.virtual_map_voxel_m, config.virtual_map_points_per_voxel),
      coarse_virtual_map_(config.coarse_virtual_map_voxel_m, config.coarse_virtual_map_points_per_voxel) {
  config_.Validate();
  if (config_.map_alignment.enabled()) alignment_ = std::make_unique<MapAlignment>(config_.map_alignment);
}

Colocation::StaticVirtualMap Colocation::BuildStaticVirtualMap(const ColocationConfig& config,
                                                               const std::vector<Eigen::Vector3d>& points_virtual) {
  StaticVirtualMap map{VoxelHashMap(config.virtual_map_voxel_m, config.virtual_map_points_per_voxel),
                       VoxelHashMap(config.coarse_virtual_map_voxel_m, config.coarse_virtual_map_points_per_voxel),
                       {}};
  map.fine.Insert(points_virtual);
  map.coarse.Insert(points_virtual);
  if (config.map_alignment.enabled()) map.points = points_virtual;
  return map;
}

void Colocation::SetStaticVirtualMap(const std::vector<Eigen::Vector3d>& points_virtual) {
  SetStaticVirtualMap(BuildStaticVirtualMap(config_, points_virtual));
}

void Colocation::SetStaticVirtualMap(StaticVirtualMap map) {
  virtual_map_ = std::move(map.fine);
  coarse_virtual_map_ = std::move(map.coarse);
  aligned_ = false;
  have_static_map_ = !virtual_map_.empty();
  if (alignment_ && have_static_map_) alignment_->SetTarget(map.points);
}

bool Colocation::AddVirtualScan(std::int64_t stamp_ns, const Eigen::Isometry3d& X_virtual_lidar,
                                const std::vector<LidarPoint>& points) {
  ++counters_.virtual_scans;
  if (!X_virtual_lidar.matrix().allFinite() || (last_virtual_scan_ns_ && stamp_ns <= *last_virtual_scan_ns_)) {
    ++counters_.virtual_scans_rejected;
    return false;
  }
  last_virtual_scan_ns_ = stamp_ns;
  if (!config_.use_virtual_scans) return true;
  // Each column was cast from the twin's pose at its own time; the twin moved as the real
  // robot did, so the real trajectory's relative motion de-skews it.
  const std::int64_t start_ns = stamp_ns + ToNs(config_.lidar_time_offset_s);
  const bool can_deskew = !trajectory_.empty() && trajectory_.front().t_ns <= start_ns;
  const Eigen::Isometry3d X_odom_lidar_start = OdomImuAt(start_ns) * config_.X_imu_lidar;
  std::vector<Eigen::Vector3d> mapped;
  mapped.reserve(points.size());
  for (const LidarPoint& point : points) {
    const Eigen::Vector3d p = point.position.cast<double>();
    if (!p.allFinite()) continue;
    Eigen::Vector3d p_start = p;
    if (can_deskew) {
      const std::int64_t t = start_ns + ToNs(point.time_offset_s);
      p_start = X_odom_lidar_start.inverse() * (OdomImuAt(t) * (config_.X_imu_lidar * p));
    }
    mapped.push_back(X_virtual_lidar * p_start);
  }
  if (!have_static_map_) {
    // Only the scans are the map: keep what is near the twin.
    virtual_map_.RemoveFarFrom(X_virtual_lidar.translation(), config_.real_map_radius_m);
    coarse_virtual_map_.RemoveFarFrom(X_virtual_lidar.translation(), config_.real_map_radius_m);
  }
  virtual_map_.Insert(mapped);
  coarse_virtual_map_.Insert(mapped);
  return true;
}

void Colocation::AddWheelSpeed(std::int64_t t_ns, double speed_mps) {
  if (!std::isfinite(speed_mps)) return;
  speed_hint_ = speed_mps;
  if (!wheel_speeds_.empty() && t_ns <= wheel_speeds_.back().first) return;
  wheel_speeds_.emplace_back(t_ns, speed_mps);
  while (wheel_speeds_.size() > 200) wheel_speeds_.pop_front();
}

std::optional<PoseOutput> Colocation::AddImu(const ImuReading& reading) {
  ++counters_.imu;
  if (!reading.accel.allFinite() || !reading.gyro.allFinite()) {
    ++counters_.imu_non_finite;
    return std::nullopt;
  }
  if (last_imu_ns_ && reading.t_ns <= *last_imu_ns_) {
    ++counters_.imu_out_of_order;
    return std::nullopt;
  }
  if (last_imu_ns_ && status_ != FilterStatus::kInitialising &&
      reading.t_ns - *last_imu_ns_ > ToNs(config_.max_imu_gap_s)) {
    ++counters_.imu_gaps;
    Reinitialise("IMU gap of " + std::to_string((reading.t_ns - *last_imu_ns_) / 1'000'000) + " ms at " +
                 std::to_string(reading.t_ns) + " ns");
  }
  last_imu_ns_ = reading.t_ns;
  last_gyro_ = reading.gyro;

  if (status_ == FilterStatus::kInitialising) {
    init_window_.push_back(reading);
    TryInitialise();
    if (status_ == FilterStatus::kInitialising) return std::nullopt;
    return MakeOutput(output_, false);
  }
  imu_buffer_.push_back(reading);
  output_.Propagate(reading);
  ProcessReadyScans();
  if (pending_.empty() && !imu_buffer_.empty() && reading.t_ns - filter_.time() > kMaxFilterLagNs) {
    AdvanceFilterTo(reading.t_ns - kMaxFilterLagNs / 2);
  }
  return MakeOutput(output_, false);
}

void Colocation::TryInitialise() {
  const std::int64_t window_ns = ToNs(config_.init_duration_s);
  while (init_window_.size() >= 2 && init_window_.back().t_ns - init_window_.front().t_ns >= window_ns) {
    Eigen::Vector3d accel_mean = Eigen::Vector3d::Zero(), gyro_mean = Eigen::Vector3d::Zero();
    for (const ImuReading& r : init_window_) {
      accel_mean += r.accel;
      gyro_mean += r.gyro;
    }
    const double n = static_cast<double>(init_window_.size());
    accel_mean /= n;
    gyro_mean /= n;
    Eigen::Vector3d accel_var = Eigen::Vector3d::Zero();
    for (const ImuReading& r : init_window_) accel_var += (r.accel - accel_mean).cwiseAbs2();
    accel_var /= n;
    const bool still = accel_var.cwiseSqrt().maxCoeff() <= config_.init_max_accel_std &&
                       gyro_mean.norm() <= config_.init_max_gyro && accel_mean.norm() > 0.5 * config_.gravity_m_s2;
    if (!still) {
      init_window_.pop_front();
      continue;
    }
    NavState x;
    // O: z against the measured support force, yaw of the IMU (the smallest rotation).
    x.q = Eigen::Quaterniond::FromTwoVectors(accel_mean.normalized(), Eigen::Vector3d::UnitZ());
    x.gyro_bias = gyro_mean;
    x.gravity = Eigen::Vector3d(0, 0, -config_.gravity_m_s2);
    const Eigen::Isometry3d X_imu_base = config_.X_base_imu.inverse();
    if (speed_hint_) x.v = x.q * (X_imu_base.linear() * Eigen::Vector3d(*speed_hint_, 0, 0));

    StateMatrix P = StateMatrix::Zero();
    const double tilt_sigma = 0.01;  // rad: the mean specific force's direction over the window
    P.block<3, 3>(kPos, kPos).diagonal().setConstant(1e-6);
    P.block<3, 3>(kVel, kVel).diagonal().setConstant(config_.initial_velocity_sigma * config_.initial_velocity_sigma);
    P.block<3, 3>(kRot, kRot).diagonal() << tilt_sigma * tilt_sigma, tilt_sigma * tilt_sigma, 1e-8;
    P.block<3, 3>(kAccelBias, kAccelBias).diagonal().setConstant(0.05 * 0.05);
    const double gyro_sigma = config_.imu.gyro_noise / std::sqrt(config_.init_duration_s) + 1e-4;
    P.block<3, 3>(kGyroBias, kGyroBias).diagonal().setConstant(gyro_sigma * gyro_sigma);
    P.block<3, 3>(kGravity, kGravity).diagonal().setConstant(0.02 * 0.02);

    const Eigen::Isometry3d X_odom_base = x.X_odom_imu() * X_imu_base;
    const Eigen::Isometry3d X_virtual_base = last_virtual_base_ ? *last_virtual_base_ : config_.initial_X_virtual_base;
    Matrix6d transform_covariance = Matrix6d::Zero();
    transform_covariance.diagonal() << config_.initial_transform_sigma_translation.cwiseAbs2(),
        config_.initial_transform_sigma_rotation.cwiseAbs2();
    const std::int64_t t_ns = init_window_.back().t_ns;
    filter_.Initialize(t_ns, x, P, X_virtual_base * X_odom_base.inverse(), transform_covariance);
    output_ = filter_;
    init_window_.clear();
    imu_buffer_.clear();
    trajectory_.clear();
    trajectory_.push_back({t_ns, x.p, x.q});
    status_ = VirtualMapUsable() ? FilterStatus::kTracking : FilterStatus::kLioOnly;
    return;
  }
}

void Colocation::Reinitialise(const std::string& why) {
  ++counters_.reinitialisations;
  last_reinitialisation_ = why;
  if (status_ != FilterStatus::kInitialising) last_virtual_base_ = MakeOutput(output_, false).X_virtual_base;
  status_ = FilterStatus::kInitialising;
  real_map_.Clear();
  real_map_pruned_at_.reset();
  aligned_ = false;
  pending_.clear();
  imu_buffer_.clear();
  init_window_.clear();
  trajectory_.clear();
  scans_without_update_ = 0;
}

void Colocation::AddScan(std::int64_t stamp_ns, const std::vector<LidarPoint>& points) {
  ++counters_.scans;
  ScanReport report;
  report.stamp_ns = stamp_ns;
  report.status = status_;
  report.input_points = points.size();
  if (last_scan_stamp_ns_ && stamp_ns <= *last_scan_stamp_ns_) {
    ++counters_.scans_out_of_order;
    report.skipped = "out of order";
    reports_.push_back(std::move(report));
    return;
  }
  last_scan_stamp_ns_ = stamp_ns;
  recent_scans_.emplace_back(stamp_ns, points);
  while (recent_scans_.size() > kRecentScans) recent_scans_.pop_front();
  if (status_ == FilterStatus::kInitialising) {
    ++counters_.scans_before_init;
    report.skipped = kSkippedInitialising;
    reports_.push_back(std::move(report));
    return;
  }
  if (config_.scan_rate_limit_hz > 0 && last_processed_stamp_ns_) {
    // Half a millisecond of slack so a 50 Hz stream limited to 5 Hz keeps every tenth scan.
    const std::int64_t period_ns = ToNs(1.0 / config_.scan_rate_limit_hz) - 500'000;
    if (stamp_ns - *last_processed_stamp_ns_ < period_ns) {
      ++counters_.scans_rate_limited;
      report.skipped = "rate limit";
      reports_.push_back(std::move(report));
      return;
    }
  }
  PendingScan scan;
  scan.stamp_ns = stamp_ns;
  scan.start_ns = stamp_ns + ToNs(config_.lidar_time_offset_s);
  float last_offset = 0;
  for (const LidarPoint& p : points) {
    if (std::isfinite(p.time_offset_s)) last_offset = std::max(last_offset, p.time_offset_s);
  }
  scan.end_ns = scan.start_ns + ToNs(last_offset);
  if (scan.end_ns <= filter_.time()) {
    ++counters_.scans_out_of_order;
    report.skipped = "older than the filter";
    reports_.push_back(std::move(report));
    return;
  }
  scan.points = points;
  pending_.push_back(std::move(scan));
  while (pending_.size() > kMaxPendingScans) {
    ++counters_.scans_without_imu;
    ScanReport dropped;
    dropped.stamp_ns = pending_.front().stamp_ns;
    dropped.status = status_;
    dropped.skipped = "no IMU data for it";
    reports_.push_back(std::move(dropped));
    pending_.pop_front();
  }
  ProcessReadyScans();
}

std::vector<ScanReport> Colocation::TakeScanReports() {
  std::vector<ScanReport> out;
  out.swap(reports_);
  return out;
}

void Colocation::ProcessReadyScans() {
  bool processed = false;
  while (!pending_.empty() && last_imu_ns_ && *last_imu_ns_ >= pending_.front().end_ns &&
         status_ != FilterStatus::kInitialising) {
    reports_.push_back(ProcessScan(pending_.front()));
    pending_.pop_front();
    processed = true;
  }
  if (processed) RebuildOutput();
}

void Colocation::AdvanceFilterTo(std::int64_t t_ns) {
  while (!imu_buffer_.empty() && imu_buffer_.front().t_ns <= t_ns) {
    filter_.Propagate(imu_buffer_.front());
    imu_buffer_.pop_front();
    trajectory_.push_back({filter_.time(), filter_.state().p, filter_.state().q});
  }
  if (t_ns > filter_.time()) {
    filter_.PropagateTo(t_ns);
    trajectory_.push_back({filter_.time(), filter_.state().p, filter_.state().q});
  }
  while (trajectory_.size() > 2 && trajectory_.front().t_ns < t_ns - kTrajectoryKeepNs) trajectory_.pop_front();
}

Eigen::Isometry3d Colocation::OdomImuAt(std::int64_t t_ns) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (trajectory_.empty()) return X;
  auto after = std::lower_bound(trajectory_.begin(), trajectory_.end(), t_ns,
                                [](const TimedPose& pose, std::int64_t t) { return pose.t_ns < t; });
  if (after == trajectory_.begin() || after == trajectory_.end()) {
    const TimedPose& nearest = after == trajectory_.end() ? trajectory_.back() : trajectory_.front();
    X.linear() = nearest.q.toRotationMatrix();
    X.translation() = nearest.p;
    return X;
  }
  const TimedPose& b = *after;
  const TimedPose& a = *(after - 1);
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  X.linear() = a.q.slerp(s, b.q).toRotationMatrix();
  X.translation() = a.p + s * (b.p - a.p);
  return X;
}

bool Colocation::VirtualMapUsable() const {
  if (!config_.drift_term || virtual_map_.empty()) return false;
  if (have_static_map_) return true;
  return last_virtual_scan_ns_ && last_imu_ns_ &&
         *last_imu_ns_ - *last_virtual_scan_ns_ <= ToNs(config_.virtual_scan_timeout_s);
}

ScanReport Colocation::ProcessScan(PendingScan& scan) {
  const auto wall_start = std::chrono::steady_clock::now();
  ScanReport report;
  report.stamp_ns = scan.stamp_ns;
  report.end_ns = scan.end_ns;
  report.input_points = scan.points.size();

  // DESIGN.md "LIS": IMU forward propagation, de-skew, voxel downsampling, then the PAM update.
  AdvanceFilterTo(scan.end_ns);
  const std::vector<Eigen::Vector3d> points_imu = DeskewToScanEnd(scan);
  report.valid_points = points_imu.size();
  const std::vector<Eigen::Vector3d> downsampled = VoxelDownsample(points_imu, config_.scan_voxel_m);
  report.downsampled_points = downsampled.size();

  const bool virtual_usable = VirtualMapUsable();
  const bool first_scan = real_map_.empty();
  const VoxelHashMap* virtual_map = nullptr;
  if (virtual_usable) virtual_map = aligned_ ? &virtual_map_ : &coarse_virtual_map_;
  report.update = filter_.Update(downsampled, real_map_, virtual_map, aligned_ ? 0 : config_.alignment_iterations,
                                 WheelVelocityAt(scan.end_ns));
  if (virtual_usable) UpdateAlignmentPhase(report.update);
  if (report.update.updated || first_scan) {
    AddScanToMaps(downsampled, scan.end_ns, report);
    status_ = virtual_usable ? FilterStatus::kTracking : FilterStatus::kLioOnly;
    scans_without_update_ = 0;
    report.pose = MakeOutput(filter_, true);
    last_processed_stamp_ns_ = scan.stamp_ns;
  } else {
    ++counters_.scans_no_effective_points;
    report.skipped = "no effective points";
    if (++scans_without_update_ >= config_.lost_after_scans) status_ = FilterStatus::kLost;
  }
  report.status = status_;
  report.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start).count();
  return report;
}

std::vector<Eigen::Vector3d> Colocation::DeskewToScanEnd(const PendingScan& scan) {
  const Eigen::Isometry3d X_imu_end_odom = OdomImuAt(scan.end_ns).inverse();
  std::vector<Eigen::Vector3d> points_imu;
  points_imu.reserve(scan.points.size());
  const double blind2 = config_.blind_radius_m * config_.blind_radius_m;
  const double far2 = config_.max_range_m * config_.max_range_m;
  bool have_column = false;
  float column_offset = 0;
  Eigen::Isometry3d X_end_column = Eigen::Isometry3d::Identity();
  for (const LidarPoint& point : scan.points) {
    const Eigen::Vector3d p = point.position.cast<double>();
    if (!p.allFinite() || !std::isfinite(point.time_offset_s)) {
      ++counters_.points_non_finite;
      continue;
    }
    const double r2 = p.squaredNorm();
    if (r2 < blind2) {
      ++counters_.points_blind;
      continue;
    }
    if (r2 > far2) {
      ++counters_.points_far;
      continue;
    }
    // A spinning lidar fires a column of points at once: one interpolation per distinct time.
    if (!have_column || point.time_offset_s != column_offset) {
      column_offset = point.time_offset_s;
      have_column = true;
      X_end_column = X_imu_end_odom * OdomImuAt(scan.start_ns + ToNs(point.time_offset_s)) * config_.X_imu_lidar;
    }
    points_imu.push_back(X_end_column * p);
  }
  return points_imu;
}

std::optional<BodyVelocity> Colocation::WheelVelocityAt(std::int64_t t_ns) const {
  if (!config_.use_wheel_speed || wheel_speeds_.empty()) return std::nullopt;
  const auto nearest = std::min_element(wheel_speeds_.begin(), wheel_speeds_.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.first - t_ns) < std::abs(b.first - t_ns);
  });
  if (std::abs(nearest->first - t_ns) > ToNs(config_.wheel_speed_max_age_s)) return std::nullopt;
  const Eigen::Matrix3d R_imu_base = config_.X_base_imu.linear().transpose();
  BodyVelocity velocity;
  velocity.v_imu = R_imu_base * Eigen::Vector3d(nearest->second, 0, 0);
  velocity.sigma = (R_imu_base * config_.wheel_speed_sigma).cwiseAbs();
  return velocity;
}

void Colocation::UpdateAlignmentPhase(const LisUpdateReport& update) {
  // Fine once the coarse alignment converged onto the surfaces; back to coarse if the fine
  // map loses the scan (T jumped, e.g. after a re-initialisation).
  if (!aligned_ && update.converged && update.virtual_mean_residual_m < kAlignedMeanResidualM) {
    aligned_ = true;
  } else if (aligned_ && update.virtual_effective_points < config_.filter.min_effective_points) {
    aligned_ = false;
  }
}

void Colocation::AddScanToMaps(const std::vector<Eigen::Vector3d>& downsampled, std::int64_t end_ns, ScanReport& report) {
  // The posterior replaces the prior at the scan end, so the next scan's de-skew starts from it.
  while (!trajectory_.empty() && trajectory_.back().t_ns >= end_ns) trajectory_.pop_back();
  trajectory_.push_back({filter_.time(), filter_.state().p, filter_.state().q});
  std::vector<Eigen::Vector3d> points_odom;
  points_odom.reserve(downsampled.size());
  const Eigen::Isometry3d X_odom_imu = filter_.state().X_odom_imu();
  for (const Eigen::Vector3d& p : downsampled) points_odom.push_back(X_odom_imu * p);
  real_map_.Insert(points_odom);
  if (!real_map_pruned_at_ ||
      (X_odom_imu.translation() - *real_map_pruned_at_).norm() > kPruneAfterRadiusFraction * config_.real_map_radius_m) {
    real_map_.RemoveFarFrom(X_odom_imu.translation(), config_.real_map_radius_m);
    real_map_pruned_at_ = X_odom_imu.translation();
  }
  if (alignment_ && alignment_->has_target() &&
      (!last_alignment_ns_ || end_ns - *last_alignment_ns_ >= ToNs(1.0 / config_.map_alignment.rate_hz))) {
    last_alignment_ns_ = end_ns;
    const MapAlignmentResult aligned = alignment_->Align(points_odom, filter_.X_virtual_odom());
    if (aligned.accepted) filter_.SetTransform(aligned.X_virtual_odom);
    report.map_aligned = aligned.accepted;
  }
  last_scan_odom_ = std::move(points_odom);
}

void Colocation::RebuildOutput() {
  output_ = filter_;
  for (const ImuReading& reading : imu_buffer_) output_.Propagate(reading);
}

PoseOutput Colocation::MakeOutput(const LisFilter& filter, bool corrected) const {
  PoseOutput out;
  out.t_ns = filter.time();
  out.corrected = corrected;
  const NavState& x = filter.state();
  const Eigen::Isometry3d X_imu_base = config_.X_base_imu.inverse();
  out.X_odom_base = x.X_odom_imu() * X_imu_base;
  out.X_virtual_base = filter.X_virtual_odom() * out.X_odom_base;
  const Eigen::Vector3d omega_imu = last_gyro_ - x.gyro_bias;
  out.v_odom = x.v + x.q * omega_imu.cross(X_imu_base.translation());
  out.v_virtual = filter.X_virtual_odom().linear() * out.v_odom;
  out.omega_base = X_imu_base.linear().transpose() * omega_imu;
  return out;
}

std::optional<PoseOutput> Colocation::LatestPose() const {
  if (status_ == FilterStatus::kInitialising) return std::nullopt;
  return MakeOutput(output_, false);
}

const std::vector<LidarPoint>* Colocation::RecentScan(std::int64_t stamp_ns) const {
  for (const auto& [stamp, points] : recent_scans_) {
    if (stamp == stamp_ns) return &points;
  }
  return nullptr;
}

}  // namespace svr::colocation
