// ColocationConfig::FromConfig: the `colocation:` mapping of deploy/config/colocation.yaml.

#include <cmath>
#include <stdexcept>
#include <string>

#include "svr/base/config.h"
#include "svr/colocation/colocation.h"

namespace svr::colocation {

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d ReadPose(const ConfigNode& node) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(node.GetInRange<double>("x", -1e4, 1e4, 0.0), node.GetInRange<double>("y", -1e4, 1e4, 0.0),
                                    node.GetInRange<double>("z", -1e4, 1e4, 0.0));
  const double roll = node.GetInRange<double>("roll_deg", -180.0, 180.0, 0.0) * kDeg;
  const double pitch = node.GetInRange<double>("pitch_deg", -90.0, 90.0, 0.0) * kDeg;
  const double yaw = node.GetInRange<double>("yaw_deg", -360.0, 360.0, 0.0) * kDeg;
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

Eigen::Vector3d ReadVector(const ConfigNode& node, const std::string& key, const Eigen::Vector3d& fallback) {
  const std::vector<double> v = node.Get<std::vector<double>>(key, {fallback.x(), fallback.y(), fallback.z()});
  if (v.size() != 3) throw node.Error(key, "must list 3 numbers, got " + std::to_string(v.size()));
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

void ReadMatching(const ConfigNode& node, PlaneMatching& m) {
  m.neighbours = node.GetInRange<int>("neighbours", 3, 8, m.neighbours);
  m.max_neighbour_m = node.GetInRange<double>("max_neighbour_m", 1e-3, 10.0, m.max_neighbour_m);
  m.max_thickness_m = node.GetInRange<double>("max_thickness_m", 1e-4, 1.0, m.max_thickness_m);
  m.max_residual_m = node.GetInRange<double>("max_residual_m", 1e-3, 10.0, m.max_residual_m);
  m.sigma_m = node.GetInRange<double>("sigma_m", 1e-4, 1.0, m.sigma_m);
  m.huber_m = node.GetInRange<double>("huber_m", 1e-4, 1.0, m.huber_m);
  if (node.Has("neighbour_search")) {
    const std::string search = node.Get<std::string>("neighbour_search");
    if (search == "block8") m.search = NeighbourSearch::kBlock8;
    else if (search == "cube27") m.search = NeighbourSearch::kCube27;
    else throw node.Error("neighbour_search", "must be block8 or cube27, got '" + search + "'");
  }
}

}  // namespace

ColocationConfig ColocationConfig::FromConfig(const ConfigNode& node) {
  ColocationConfig c;
  c.drift_term = node.Get<bool>("drift_term", c.drift_term);
  if (auto imu = node.OptionalChild("imu_noise")) {
    c.imu.accel_noise = imu->GetInRange<double>("accel_noise", 0.0, 10.0, c.imu.accel_noise);
    c.imu.gyro_noise = imu->GetInRange<double>("gyro_noise", 0.0, 10.0, c.imu.gyro_noise);
    c.imu.accel_bias_walk = imu->GetInRange<double>("accel_bias_walk", 0.0, 10.0, c.imu.accel_bias_walk);
    c.imu.gyro_bias_walk = imu->GetInRange<double>("gyro_bias_walk", 0.0, 10.0, c.imu.gyro_bias_walk);
  }
  if (auto extrinsics = node.OptionalChild("extrinsics")) {
    if (auto lidar = extrinsics->OptionalChild("imu_lidar")) c.X_imu_lidar = ReadPose(*lidar);
    if (auto imu = extrinsics->OptionalChild("base_imu")) c.X_base_imu = ReadPose(*imu);
    c.lidar_time_offset_s = extrinsics->GetInRange<double>("lidar_time_offset_s", -1.0, 1.0, c.lidar_time_offset_s);
  }
  c.gravity_m_s2 = node.GetInRange<double>("gravity_m_s2", 9.0, 10.5, c.gravity_m_s2);
  if (auto points = node.OptionalChild("points")) {
    c.blind_radius_m = points->GetInRange<double>("blind_radius_m", 0.0, 10.0, c.blind_radius_m);
    c.max_range_m = points->GetInRange<double>("max_range_m", 0.1, 1000.0, c.max_range_m);
    c.scan_voxel_m = points->GetInRange<double>("scan_voxel_m", 1e-3, 10.0, c.scan_voxel_m);
  }
  if (auto maps = node.OptionalChild("maps")) {
    c.real_map_voxel_m = maps->GetInRange<double>("real_voxel_m", 1e-3, 10.0, c.real_map_voxel_m);
    c.real_map_points_per_voxel = maps->GetInRange<int>("real_points_per_voxel", 1, 1000, c.real_map_points_per_voxel);
    c.real_map_radius_m = maps->GetInRange<double>("real_radius_m", 0.5, 1e4, c.real_map_radius_m);
    c.virtual_map_voxel_m = maps->GetInRange<double>("virtual_voxel_m", 1e-3, 10.0, c.virtual_map_voxel_m);
    c.virtual_map_points_per_voxel =
        maps->GetInRange<int>("virtual_points_per_voxel", 1, 1000, c.virtual_map_points_per_voxel);
    c.coarse_virtual_map_voxel_m =
        maps->GetInRange<double>("coarse_virtual_voxel_m", 1e-3, 10.0, c.coarse_virtual_map_voxel_m);
    c.coarse_virtual_map_points_per_voxel =
        maps->GetInRange<int>("coarse_virtual_points_per_voxel", 1, 1000, c.coarse_virtual_map_points_per_voxel);
    c.use_virtual_scans = maps->Get<bool>("use_virtual_scans", c.use_virtual_scans);
    c.virtual_scan_timeout_s = maps->GetInRange<double>("virtual_scan_timeout_s", 0.01, 60.0, c.virtual_scan_timeout_s);
  }
  if (auto matching = node.OptionalChild("real_matching")) ReadMatching(*matching, c.filter.real);
  if (auto matching = node.OptionalChild("virtual_matching")) ReadMatching(*matching, c.filter.virtual_);
  if (auto solver = node.OptionalChild("solver")) {
    c.filter.max_iterations = solver->GetInRange<int>("max_iterations", 1, 100, c.filter.max_iterations);
    c.filter.converged_position_m = solver->GetInRange<double>("converged_position_m", 1e-9, 1.0, c.filter.converged_position_m);
    c.filter.converged_rotation_rad =
        solver->GetInRange<double>("converged_rotation_rad", 1e-9, 1.0, c.filter.converged_rotation_rad);
    c.filter.drift_point_stride = solver->GetInRange<int>("drift_point_stride", 1, 1000, c.filter.drift_point_stride);
    c.alignment_iterations = solver->GetInRange<int>("alignment_iterations", 1, 1000, c.alignment_iterations);
    c.filter.reassociate_position_m =
        solver->GetInRange<double>("reassociate_position_m", 0.0, 1.0, c.filter.reassociate_position_m);
    c.filter.reassociate_rotation_rad =
        solver->GetInRange<double>("reassociate_rotation_rad", 0.0, 1.0, c.filter.reassociate_rotation_rad);
    c.filter.rho = solver->GetInRange<double>("rho", 1e-6, 1e6, c.filter.rho);
    c.filter.rho_growth = solver->GetInRange<double>("rho_growth", 1.0, 100.0, c.filter.rho_growth);
    c.filter.rho_max = solver->GetInRange<double>("rho_max", 1e-6, 1e9, c.filter.rho_max);
    c.filter.min_effective_points = solver->GetInRange<int>("min_effective_points", 6, 100000, c.filter.min_effective_points);
    c.filter.transform_walk_translation =
        ReadVector(*solver, "transform_walk_translation", c.filter.transform_walk_translation);
    c.filter.transform_walk_rotation = ReadVector(*solver, "transform_walk_rotation", c.filter.transform_walk_rotation);
    c.filter.degenerate_ratio = solver->GetInRange<double>("degenerate_ratio", 0.0, 1.0, c.filter.degenerate_ratio);
  }
  if (auto init = node.OptionalChild("initialisation")) {
    c.init_duration_s = init->GetInRange<double>("duration_s", 0.05, 10.0, c.init_duration_s);
    c.init_max_accel_std = init->GetInRange<double>("max_accel_std", 1e-4, 10.0, c.init_max_accel_std);
    c.init_max_gyro = init->GetInRange<double>("max_gyro", 1e-5, 10.0, c.init_max_gyro);
    if (auto pose = init->OptionalChild("virtual_pose")) c.initial_X_virtual_base = ReadPose(*pose);
    c.initial_transform_sigma_translation =
        ReadVector(*init, "transform_sigma_translation", c.initial_transform_sigma_translation);
    Eigen::Vector3d rotation_deg = c.initial_transform_sigma_rotation / kDeg;
    rotation_deg = ReadVector(*init, "transform_sigma_rotation_deg", rotation_deg);
    c.initial_transform_sigma_rotation = rotation_deg * kDeg;
    c.initial_velocity_sigma = init->GetInRange<double>("velocity_sigma", 1e-4, 10.0, c.initial_velocity_sigma);
  }
  if (auto robustness = node.OptionalChild("robustness")) {
    c.max_imu_gap_s = robustness->GetInRange<double>("max_imu_gap_s", 1e-3, 10.0, c.max_imu_gap_s);
    c.lost_after_scans = robustness->GetInRange<int>("lost_after_scans", 1, 100000, c.lost_after_scans);
  }
  if (auto alignment = node.OptionalChild("map_alignment")) {
    c.map_alignment.method = alignment->Get<std::string>("method", c.map_alignment.method);
    c.map_alignment.rate_hz = alignment->GetInRange<double>("rate_hz", 0.01, 100.0, c.map_alignment.rate_hz);
    c.map_alignment.max_correspondence_m =
        alignment->GetInRange<double>("max_correspondence_m", 1e-3, 10.0, c.map_alignment.max_correspondence_m);
    c.map_alignment.ndt_resolution_m =
        alignment->GetInRange<double>("ndt_resolution_m", 1e-2, 10.0, c.map_alignment.ndt_resolution_m);
    c.map_alignment.max_iterations = alignment->GetInRange<int>("max_iterations", 1, 1000, c.map_alignment.max_iterations);
    c.map_alignment.target_voxel_m = alignment->GetInRange<double>("target_voxel_m", 1e-3, 10.0, c.map_alignment.target_voxel_m);
    c.map_alignment.max_fitness_m2 = alignment->GetInRange<double>("max_fitness_m2", 1e-6, 100.0, c.map_alignment.max_fitness_m2);
  }
  if (auto wheel = node.OptionalChild("wheel_speed")) {
    c.use_wheel_speed = wheel->Get<bool>("enabled", c.use_wheel_speed);
    c.wheel_speed_sigma = ReadVector(*wheel, "sigma", c.wheel_speed_sigma);
    c.wheel_speed_max_age_s = wheel->GetInRange<double>("max_age_s", 1e-3, 10.0, c.wheel_speed_max_age_s);
  }
  c.scan_rate_limit_hz = node.GetInRange<double>("scan_rate_limit_hz", 0.0, 1000.0, c.scan_rate_limit_hz);
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw node.Error("", e.what());
  }
  return c;
}

}  // namespace svr::colocation
