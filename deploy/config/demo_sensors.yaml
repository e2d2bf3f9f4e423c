# svr_demo_sensors: synthetic streams for trying the DDS runtime and the svr CLI.
imu:
  rate_hz: 200            # Hz
  frame_id: imu_link
  topic: /svr/demo/imu
  yaw_rate_rad_s: 0.3     # constant turn of the synthetic vehicle
lidar:
  rate_hz: 10             # Hz, one full sweep per message
  beams: 16
  points_per_beam: 1800   # horizontal resolution 0.2 deg
  room_radius_m: 5.0
  frame_id: lidar_link
  topic: /svr/demo/lidar/points
