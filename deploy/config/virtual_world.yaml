# svr_virtual_world (services/virtual_world). Paths are relative to this file.
virtual_world:
  scenario: ../scenarios/cut_in.yaml   # its `world` is the twin
  tick_rate_hz: 50
  lidar: {enabled: true, preset: spinning16}
  camera: {enabled: true, overscan_px: 32}  # rendered margin beyond the real image (docs/synthesis.md "Overscan")
  static_map: {density_m: 0.05, max_points: 500000}
  pose_buffer: {extrapolation_horizon_s: 0.1}
  passthrough: {rate_hz: 0}             # 0 = every ground-truth sample; 5 = an RTK-GPS-like fix
node:
  ego_pose: passthrough                 # passthrough | colocation
  passthrough_calibration: ground_truth # ground_truth | config (passthrough.X_virtual_physical)
  render_lidar: true
  render_camera: true
  exit_when_finished: false
  progress_period_s: 2
  min_progress_m: 1.0
