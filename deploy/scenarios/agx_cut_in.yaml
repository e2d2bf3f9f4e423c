# Cut-in (NHTSA pre-crash typology: vehicle changing lanes / pulling out), on agx_indoor.
# Format: docs/worlds.md ("Scenarios").
#
# The loop's two lanes run in opposite directions, so no car can change into the ego's lane
# from a lane of the same direction; instead a car parked in the infield pulls out across the
# inner lane into the ego's (outer) lane just ahead of it on the north straight, slower than the
# ego, then brakes hard to a standstill for 3 s before it drives on round the north-west curve.
#
# Why the numbers (agx_indoor: lane 0 runs west along the north straight at y = 1.425 from
# x = 1.415 (s = 5.45 m) to x = -1.415 (s = 8.28 m); the infield ends at y = 0.75, the table
# at y = 0.3; the north-west curve of lane 0 has radius 1.025 m about (-1.4, 0.4)):
# - ego rear axle at s = 1.4 m (x = 1.4 on the south straight, just past stop_east, so no red
#   light on this lap): round the east curves it reaches the north straight after about 8 s.
# - the cutter waits at (0.5, 0.55) heading north-west. When the ego's rear axle comes within
#   1.8 m of it (ego in the north-east curve, about 6.5 s) it pulls out at 0.35 m/s along
#   (0.2, 0.95), (-0.1, 1.3) into the lane centre at (-0.4, 1.425): 1.3 m, about 3.9 s, entering
#   the ego's lane a few tenths of a metre ahead of the ego's bumper.
# - 4.5 s after pulling out (1.3 m of waypoints plus about 0.2 m of the lane) it brakes at
#   2.5 m/s^2 and stands in the ego's lane on the north straight for 3 s (a blind
#   ego at 0.5 m/s, closing at 0.15 m/s before that, runs into it); then it drives on at
#   0.35 m/s round the curve and stops at the end of its waypoints on the west straight.
# - 20 s: the ego follows it into the north-west curve.
name: agx_cut_in
world: ../worlds/agx_indoor.yaml
physical: ../worlds/agx_indoor.physical.yaml
duration_s: 20
seed: 1
ego:
  start: {road: loop, lane: 0, s_m: 1.4}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: loop, lane: 0}
agents:
  - id: cutter
    kind: vehicle
    waypoints:
      - {xy: [0.5, 0.55]}
      - {xy: [0.2, 0.95]}
      - {xy: [-0.1, 1.3]}
      - {xy: [-0.4, 1.425]}
      - {xy: [-1.4, 1.425]}
      - {xy: [-1.6653, 1.3901]}
      - {xy: [-1.9125, 1.2877]}
      - {xy: [-2.1248, 1.1248]}
      - {xy: [-2.2877, 0.9125]}
      - {xy: [-2.3901, 0.6653]}
      - {xy: [-2.425, 0.4]}
      - {xy: [-2.425, -0.4]}
    speed_mps: 0.0
    events:
      - id: pull_out
        when: {ego_distance_below_m: 1.8}
        do: {set_speed_mps: 0.35, accel_mps2: 1.0}
      - id: brake
        when: {after_event: {id: pull_out, delay_s: 4.5}}
        do: {stop: true, accel_mps2: 2.5}
      - id: drive_on
        when: {after_event: {id: brake, delay_s: 3.0}}
        do: {set_speed_mps: 0.35, accel_mps2: 1.0}
