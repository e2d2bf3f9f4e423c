# Red-light violation (NHTSA pre-crash typology: straight crossing paths, running a red light),
# on agx_indoor. Format: docs/worlds.md ("Scenarios").
#
# The ego drives counter-clockwise in the outer lane (lane 0) at 0.5 m/s and has to stop at
# stop_east for light_east's red. A cart waits in the gap between the track and the south wall,
# just past the stop line, on an imagined crossing into the infield whose light is red whenever
# the ego's is green. When the ego's light turns green the cart runs its red and crosses both
# lanes in front of the ego, which has to wait for it before it drives on.
#
# Why the numbers (agx_indoor: lane 0 s is x on the south straight for x >= 0 and 13.63 + x for
# x < 0; stop_east at x = 1.2; light_east red 0..8 s, green 8..16 s; the lane centre is at
# y = -1.425, the road edges at y = -1.65 and -0.75, the south wall's inner face at y = -2.15):
# - ego rear axle at s = 12.43 m (x = -1.2), front bumper at x = -0.94: 2.1 m to the line, about
#   4.5 s at 0.5 m/s; braking gently (IDM) it stands at the line (front at x = 1.15) from about
#   6 s until 8 s.
# - the cart (0.32 m x 0.22 m, heading north) waits at (1.65, -1.98), its front 0.17 m off the
#   road edge and its near side (x = 1.54) 0.39 m past the ego's standing front bumper. On green
#   it accelerates at 2 m/s^2 to 0.8 m/s: it is in the ego's lane from about 8.4 s to 9.3 s
#   and off the road into the infield (y = -0.45) by about 10 s. An ego that went on green
#   without looking would have its bumper at its side by about 9 s.
# - 20 s: the ego drives on through the east curve and the east straight.
name: agx_red_light
world: ../worlds/agx_indoor.yaml
physical: ../worlds/agx_indoor.physical.yaml
duration_s: 20
seed: 1
ego:
  start: {road: loop, lane: 0, s_m: 12.43}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: loop, lane: 0}
agents:
  - id: violator
    kind: vehicle
    waypoints:
      - {xy: [1.65, -1.98]}
      - {xy: [1.65, -0.45]}
    speed_mps: 0.0
    events:
      - id: run_the_red
        when: {light: {id: light_east, state: green}}
        do: {set_speed_mps: 0.8, accel_mps2: 2.0}
