# svr_policy (services/policy) with a person driving through a joystick or wheel: the teleop
# keys deploy/config/policy.yaml does not reach. Defaults: a Logitech G29 with pedals as the
# Linux hid-logitech driver exposes it; check a device with jstest and override. Paths are
# relative to this file.
scenario: ../scenarios/cut_in.yaml   # the route the turn commands follow
driver: teleop
teleop:
  device: /dev/input/js0
  steer_axis: 0
  invert_steer: true          # raw negative (wheel left) -> steer left
  steer_gain: 1.0             # 900 deg lock to lock onto the LIMO's full steer
  throttle_axis: 2
  brake_axis: 3
  throttle_released: 32767    # the G29's pedals span the whole axis
  throttle_pressed: -32767
  brake_released: 32767
  brake_pressed: -32767
  estop_button: 0             # "cross"; -1 = none
  mode_button: 1              # "square"; -1 = none
