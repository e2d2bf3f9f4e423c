#include "svr/colocation/colocation_parameters.h"

#include "svr/colocation/colocation_node_config.h"

namespace svr::colocation {
namespace {

// The six keys of a pose read by ReadPose, under `prefix`, with what the pose is.
void AddPose(std::vector<ParameterDoc>& docs, const std::string& prefix, const std::string& pose) {
  docs.push_back({prefix + ".x", pose + ": x, m"});
  docs.push_back({prefix + ".y", pose + ": y, m"});
  docs.push_back({prefix + ".z", pose + ": z, m"});
  docs.push_back({prefix + ".roll_deg", pose + ": roll about x, deg"});
  docs.push_back({prefix + ".pitch_deg", pose + ": pitch about y, deg"});
  docs.push_back({prefix + ".yaw_deg", pose + ": yaw about z, deg (applied yaw, then pitch, then roll)"});
}

// The plane matching of one map (real_matching or virtual_matching).
void AddMatching(std::vector<ParameterDoc>& docs, const std::string& prefix, const std::string& map) {
  docs.push_back({prefix + ".neighbours", "k of the k-nearest-neighbour plane fit in the " + map});
  docs.push_back({prefix + ".max_neighbour_m", "neighbours farther than this from the point are not used, m"});
  docs.push_back({prefix + ".max_thickness_m", "a fitted plane thicker than this is rejected, m"});
  docs.push_back({prefix + ".max_residual_m", "a point farther than this from its plane is not associated, m"});
  docs.push_back({prefix + ".sigma_m", "standard deviation of a point-to-plane residual, m"});
  docs.push_back({prefix + ".huber_m", "residuals beyond this are down-weighted (Huber), m"});
  docs.push_back({prefix + ".neighbour_search",
                  "map voxels a neighbour query looks at: block8 (the 8 nearest, the default) or cube27"});
}

std::vector<ParameterDoc> MakeDocs() {
  std::vector<ParameterDoc> docs = {
      {"colocation.drift_term",
       "replaced by node.method's (true only for lis) once read; false lets map_alignment.method name a baseline"},
      {"colocation.imu_noise.accel_noise", "accelerometer noise density of the robot's IMU, m/s^2/sqrt(Hz)"},
      {"colocation.imu_noise.gyro_noise", "gyroscope noise density, rad/s/sqrt(Hz)"},
      {"colocation.imu_noise.accel_bias_walk", "accelerometer bias random walk, m/s^3/sqrt(Hz)"},
      {"colocation.imu_noise.gyro_bias_walk", "gyroscope bias random walk, rad/s^2/sqrt(Hz)"},
  };
  AddPose(docs, "colocation.extrinsics.imu_lidar", "lidar in the IMU frame (X_imu_lidar)");
  AddPose(docs, "colocation.extrinsics.base_imu", "IMU in the base frame (X_base_imu)");
  docs.push_back({"colocation.extrinsics.lidar_time_offset_s", "added to lidar stamps to get IMU time, s"});
  docs.push_back({"colocation.gravity_m_s2", "local gravity, m/s^2"});
  docs.push_back({"colocation.points.blind_radius_m", "points nearer the lidar than this are dropped, m"});
  docs.push_back({"colocation.points.max_range_m", "points farther than this are dropped, m"});
  docs.push_back({"colocation.points.scan_voxel_m", "voxel size each scan is downsampled to before the update, m"});
  docs.push_back({"colocation.maps.real_voxel_m", "voxel size of the filter's own (real) map, m"});
  docs.push_back({"colocation.maps.real_points_per_voxel", "points kept per voxel of the real map"});
  docs.push_back({"colocation.maps.real_radius_m", "real-map voxels farther from the robot than this are forgotten, m"});
  docs.push_back({"colocation.maps.virtual_voxel_m", "voxel size of the fine virtual map (tracking), m"});
  docs.push_back({"colocation.maps.virtual_points_per_voxel", "points kept per voxel of the fine virtual map"});
  docs.push_back({"colocation.maps.coarse_virtual_voxel_m",
                  "voxel size of the coarse virtual map the first alignment from the calibration uses, m"});
  docs.push_back({"colocation.maps.coarse_virtual_points_per_voxel", "points kept per voxel of the coarse virtual map"});
  docs.push_back({"colocation.maps.use_virtual_scans",
                  "also build the virtual map from virtual scans (false: the twin's static map only; virtual scans "
                  "carry virtual agents)"});
  docs.push_back({"colocation.maps.virtual_scan_timeout_s",
                  "with use_virtual_scans: no virtual scan for this long falls back to LIO only, s"});
  AddMatching(docs, "colocation.real_matching", "real map");
  AddMatching(docs, "colocation.virtual_matching", "virtual map (the drift term)");
  docs.insert(docs.end(), {
      {"colocation.solver.max_iterations", "penalty alternating minimization iterations per scan"},
      {"colocation.solver.converged_position_m", "iterations stop when every step moves less than this, m"},
      {"colocation.solver.converged_rotation_rad", "... and turns less than this, rad"},
      {"colocation.solver.drift_point_stride", "the drift term uses every n-th point of the scan"},
      {"colocation.solver.alignment_iterations", "iteration cap while aligning from the calibration on the coarse map"},
      {"colocation.solver.reassociate_position_m",
       "points are re-associated when the pose moved more than this since the last association, m"},
      {"colocation.solver.reassociate_rotation_rad", "... or turned more than this, rad"},
      {"colocation.solver.rho", "penalty weight of the real/virtual copy difference at the first iteration"},
      {"colocation.solver.rho_growth", "factor the penalty grows by per iteration"},
      {"colocation.solver.rho_max", "largest penalty weight"},
      {"colocation.solver.min_effective_points", "fewer associated real points than this: the scan does not update"},
      {"colocation.solver.transform_walk_translation",
       "random walk of the virtual<-real transform per sqrt(s): x, y, z, m"},
      {"colocation.solver.transform_walk_rotation", "... and roll, pitch, yaw, rad"},
      {"colocation.solver.degenerate_ratio",
       "smallest over largest eigenvalue of the pose information below which a scan is flagged degenerate"},
      {"colocation.initialisation.duration_s",
       "static interval the IMU initialises from (gravity direction, gyro bias), s"},
      {"colocation.initialisation.max_accel_std", "per-axis accelerometer std dev allowed in that interval, m/s^2"},
      {"colocation.initialisation.max_gyro", "mean gyro magnitude allowed in it (then it is the bias), rad/s"},
  });
  AddPose(docs, "colocation.initialisation.virtual_pose",
          "with node.initial_pose config, the robot's start in the twin (X_virtual_base)");
  docs.insert(docs.end(), {
      {"colocation.initialisation.transform_sigma_translation",
       "prior std dev of the virtual<-real transform: how far off the calibration may be, x, y, z, m"},
      {"colocation.initialisation.transform_sigma_rotation_deg", "... and roll, pitch, yaw, deg"},
      {"colocation.initialisation.velocity_sigma", "prior std dev of the initial velocity, m/s"},
      {"colocation.robustness.max_imu_gap_s",
       "a longer gap between IMU readings re-initialises the filter (shorter ones are bridged), s"},
      {"colocation.robustness.lost_after_scans", "consecutive scans without effective points before the status is lost"},
      {"colocation.map_alignment.method",
       "none, gicp or ndt: the registration baseline; node.method lio_gicp sets gicp when this is none, the other "
       "methods set none"},
      {"colocation.map_alignment.rate_hz", "registrations of the scan to the twin's static map per second, Hz"},
      {"colocation.map_alignment.max_correspondence_m", "GICP correspondence distance, m"},
      {"colocation.map_alignment.ndt_resolution_m", "NDT cell size, m"},
      {"colocation.map_alignment.max_iterations", "registration iterations"},
      {"colocation.map_alignment.target_voxel_m", "the static map is thinned to this voxel size first, m"},
      {"colocation.map_alignment.max_fitness_m2",
       "a registration with a worse mean squared point distance is refused, m^2"},
      {"colocation.wheel_speed.enabled",
       "wheel speed forward and no sideways or vertical motion as a measurement in each update"},
      {"colocation.wheel_speed.sigma", "its std dev along base x, y, z, m/s"},
      {"colocation.wheel_speed.max_age_s", "a wheel speed sample farther than this from the scan end is not used, s"},
      {"colocation.scan_rate_limit_hz", "at most this many scans processed per second; 0 = every scan, Hz"},
      {"node.method",
       "lis (the drift term), lio (plain LIO, transform held) or lio_gicp (LIO and periodic GICP to the twin's "
       "map)"},
      {"node.publish_at_imu_rate", "poses at every IMU reading; false: only at scan updates (the low-rate baseline)"},
      {"node.initial_pose",
       "scenario (the scenario's ego start in the twin is the calibration) or config "
       "(colocation.initialisation.virtual_pose)"},
      {"node.scenario", "scenario file whose ego start is the initial virtual pose, relative to this file"},
  });
  return docs;
}

}  // namespace

const std::vector<ParameterDoc>& ColocationParameterDocs() {
  static const std::vector<ParameterDoc> docs = MakeDocs();
  return docs;
}

ParameterTableSpec ColocationParameterTable() {
  return {"colocation",
          {{"deploy/config/colocation.yaml", ""},
           {"deploy/config/colocation.lio_gicp.yaml",
            "where the file has these sections, which act with node.method lio_gicp and node.initial_pose config"}},
          [](const ConfigNode& root) { ColocationNodeConfig::FromConfig(root); },
          ColocationParameterDocs()};
}

}  // namespace svr::colocation
