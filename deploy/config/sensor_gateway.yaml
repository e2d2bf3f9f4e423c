# svr_sensor_gateway (services/sensor_gateway). Paths are relative to this file.
source: sim                 # sim | ros2 | replay
status_rate_hz: 50          # /svr/drive/status; the ros2 source's command rate
arbitration:
  command_timeout_s: 0.2    # watchdog: brake to a stop when no valid command arrives this long
  max_future_stamp_s: 0.05
  mode: auto_expert         # manual | auto_expert | auto_policy (a fresh human command always wins)
sim:
  scenario: ../scenarios/cut_in.yaml   # its physical world (world + perturbation) and start
  wait_for_command_s: 30    # hold the start until a driver sends a first valid command
  start_time_ns: 1000000000 # sim time starts at 1 s: to /clock readers 0 means "no clock yet"
  real_time_factor: 1.0     # 0 = as fast as possible
  seed: 1
  noise: realistic          # realistic | ideal
  imu:            {enabled: true, rate_hz: 200}
  lidar:          {enabled: true, rate_hz: 20, model: spinning16}
  camera:         {enabled: true, rate_hz: 15, width: 320, height: 240}
  wheel_odometry: {enabled: true, rate_hz: 50}
  ground_truth:   {enabled: true, rate_hz: 100}
  clock:          {enabled: true, rate_hz: 100}
replay:                     # a bag recorded from a robot (svr_recorder, or ros2 bag record of its drivers)
  bag: ""                   # e.g. ../../out/main/bag; robot topic names are mapped as in ros2:
  rate: 1.0
  start_offset_s: 0
  loop: false
  ground_truth: true        # also replay /svr/sim/... of a bag recorded in the sim
  realtime_priority: 10     # SCHED_FIFO for the player's threads where permitted (0 = off)
ros2:                       # a real robot's driver topics (AgileX LIMO defaults)
  lidar_points: /points
  scan: ""                  # e.g. /scan: a LaserScan converted to /svr/real/lidar/points
  imu: /imu
  camera_image: /camera/color/image_raw
  camera_info: /camera/color/camera_info
  odom: /odom
  cmd_vel: /cmd_vel
  command_output: twist     # twist (geometry_msgs/Twist) | ackermann (AckermannDriveStamped)
