# svr_virtual_world (services/virtual_world) with the passthrough calibration given here instead
# of taken from the sim's truth, and the ego's body and the sensor mounts written out (the
# robot's: svr::sim::RobotLidar, RobotCamera): the keys deploy/config/virtual_world.yaml does
# not reach. Every other key keeps its default (see that file). Paths are relative to this file.
virtual_world:
  scenario: ../scenarios/cut_in.yaml
  ego: {length_m: 0.322, width_m: 0.22, height_m: 0.251, footprint_center_offset_m: 0.1}   # the LIMO
  lidar:
    mount: {x_m: 0.05, y_m: 0, z_m: 0.2, yaw_deg: 0}              # X_base_lidar
  camera:
    mount: {x_m: 0.12, y_m: 0, z_m: 0.16, pitch_down_deg: 8.594}  # X_base_camera, looking forward
  passthrough:
    # The inverse of mocam_city.physical.yaml's offset (X_physical_virtual: 0.18, 0.24, -2 deg).
    X_virtual_physical: {x_m: -0.1715, y_m: -0.2461, yaw_deg: 2.0}
node:
  ego_pose: passthrough
  passthrough_calibration: config
