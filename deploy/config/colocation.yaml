# svr_colocation (services/colocation): the drift-aware lidar-inertial synchronizer (LIS).
# Paths are relative to this file. Every key is optional; the values below are the defaults
# the code has, written out so an operator sees them.
node:
  method: lis                 # lis (drift term) | lio (plain LIO) | lio_gicp (LIO + GICP to the twin's map)
  publish_at_imu_rate: true   # false: poses only at scan updates
  initial_pose: scenario      # the scenario's ego start in the twin is the offline calibration
  scenario: ../scenarios/cut_in.yaml
colocation:
  imu_noise:                  # the robot IMU's Allan-variance figures (consumer MEMS)
    accel_noise: 0.00392      # m/s^2/sqrt(Hz)
    gyro_noise: 0.0000873     # rad/s/sqrt(Hz)
    accel_bias_walk: 0.0004   # m/s^3/sqrt(Hz)
    gyro_bias_walk: 0.00002   # rad/s^2/sqrt(Hz)
  extrinsics:                 # the LIMO-class robot of svr::sim::RobotLidar(): IMU at the rear axle
    imu_lidar: {x: 0.05, y: 0, z: 0.2, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}
    base_imu: {x: 0, y: 0, z: 0}
    lidar_time_offset_s: 0
  points: {blind_radius_m: 0.15, max_range_m: 30, scan_voxel_m: 0.1}
  maps:
    real_voxel_m: 0.1
    real_points_per_voxel: 5
    real_radius_m: 15
    virtual_voxel_m: 0.1
    virtual_points_per_voxel: 5
    coarse_virtual_voxel_m: 0.25
    coarse_virtual_points_per_voxel: 20
    use_virtual_scans: false  # the twin's static map is the virtual map (virtual scans carry virtual agents)
  real_matching:              # point-to-plane association against the filter's own map
    neighbours: 5
    max_neighbour_m: 0.5
    max_thickness_m: 0.05
    max_residual_m: 0.3
    sigma_m: 0.02
    huber_m: 0.05
    neighbour_search: block8  # block8 | cube27
  virtual_matching:           # ... and against the virtual map (the drift term)
    neighbours: 5
    max_neighbour_m: 0.5
    max_thickness_m: 0.05
    max_residual_m: 0.3
    sigma_m: 0.02
    huber_m: 0.05
    neighbour_search: block8
  solver:
    max_iterations: 6
    alignment_iterations: 20  # while aligning from the calibration on the coarse map
    rho: 1.0
    rho_growth: 2.0
    drift_point_stride: 3
    transform_walk_translation: [0.01, 0.01, 0.002]  # m per sqrt(s): the virtual<-real transform's random walk
    transform_walk_rotation: [0.0001, 0.0001, 0.003]  # rad per sqrt(s)
  initialisation:
    duration_s: 0.5           # a static interval: gravity direction and gyro bias
    transform_sigma_translation: [0.5, 0.5, 0.05]   # m: how far off the calibration may be
    transform_sigma_rotation_deg: [0.3, 0.3, 5.7]
  robustness:
    max_imu_gap_s: 0.5        # a longer gap re-initialises (shorter ones are bridged by propagation)
    lost_after_scans: 10
  wheel_speed:                # wheel speed forward, no sideways or vertical motion, in each update
    enabled: true
    sigma: [0.03, 0.02, 0.02] # m/s along base x, y, z
    max_age_s: 0.1
  scan_rate_limit_hz: 0       # > 0 processes at most this many scans per second
