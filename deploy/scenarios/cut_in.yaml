# Cut-in (NHTSA pre-crash typology: vehicle changing lanes, same direction), on mocam_city.
# Format: docs/worlds.md ("Scenarios").
#
# The ego cruises east in lane 0 of the avenue main_ew at 0.5 m/s. A car in lane 1 (the other
# eastbound lane) starts half a metre behind it at the same speed, speeds up to 0.8 m/s, passes
# it, cuts into lane 0 once it is 0.6 m ahead (past x_west) and brakes hard to a standstill in
# front of the ego, which has to stop. 1.5 s later the cutter drives on at 0.5 m/s and crosses
# x_east on green.
#
# Why the numbers (mocam_city: x_west's square spans s = 3.6..5.4 m along main_ew, light_w_eb
# is green 0..5 s; stop_e_eb at s = 8.5 m, light_e_eb green 9..14 s; x = s - 7):
# - ego rear axle at s = 1.4 m (footprint centre 1.5 m, front bumper 1.66 m); cutter centre at
#   s = 1.0 m, 0.5 m behind.
# - at 4 s the cutter (front at s = 3.16 m) accelerates at 0.5 m/s^2 to 0.8 m/s; both cross
#   stop_w_eb (s = 3.5 m) before 5 s, on green. The cutter gains 0.09 m during the ramp and
#   0.3 m/s after it, so it is 0.6 m ahead centre to centre (the ahead_of_ego_m trigger, 0.28 m
#   between bumpers) at about 8.0 s, its rear at s = 5.95 m, past x_west.
# - the lane change takes 1 s; 0.2 s after it ends (9.2 s) the cutter brakes at 3 m/s^2 from
#   0.8 m/s (0.27 s, 0.11 m) and stands at s = 7.19 m (x = 0.19) from 9.5 s, its rear 0.6 m
#   ahead of the ego's front bumper then: 1.2 s to contact at 0.5 m/s.
# - it drives on at 10.7 s (1 m/s^2 to 0.5 m/s) and crosses stop_e_eb at about 13.3 s, on
#   green. The ego, following, reaches that line in x_east's yellow.
# - 20 s: the cut-in is over by 11 s; the rest shows the ego moving off again.
name: cut_in
world: ../worlds/mocam_city.yaml
physical: ../worlds/mocam_city.physical.yaml
duration_s: 20
seed: 1
ego:
  start: {road: main_ew, lane: 0, s_m: 1.4}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: main_ew, lane: 0}
agents:
  - id: cutter
    kind: vehicle
    start: {road: main_ew, lane: 1, s_m: 1.0}
    speed_mps: 0.5
    obeys_lights: true
    events:
      - id: accelerate
        when: {time_s: 4.0}
        do: {set_speed_mps: 0.8, accel_mps2: 0.5}
      - id: cut_in
        when: {ahead_of_ego_m: 0.6}
        do: {change_lane: 0, duration_s: 1.0}
      - id: brake
        when: {after_event: {id: cut_in, delay_s: 1.2}}
        do: {stop: true, accel_mps2: 3.0}
      - id: drive_on
        when: {after_event: {id: brake, delay_s: 1.5}}
        do: {set_speed_mps: 0.5, accel_mps2: 1.0}
