# Red-light violation (NHTSA pre-crash typology: straight crossing paths, running a red light),
# on mocam_city. Format: docs/worlds.md ("Scenarios").
#
# The ego drives east in lane 0 of the avenue main_ew at 0.5 m/s, through x_west on green,
# and approaches x_east while its light (light_e_eb) is green. A car waiting on east_ns south
# of x_east (lane 0, northbound) ignores the lights: when the ego comes within 3.9 m of it, it
# drives north at 0.9 m/s through its red (light_e_nb) and crosses the avenue just in front of
# the ego.
#
# Why the numbers (mocam_city: stop_w_eb at s = 3.5 m, stop_e_eb at s = 8.5 m along main_ew,
# x = s - 7; light_w_eb green 0..5 s; light_e_eb green 9..14 s; light_e_nb red 8..17 s; x_east's
# square spans y = -0.9..0.9 m; the ego's lane 0 is at y = -0.675 m, east_ns lane 0 at
# x = 2.725 m, its s = y + 4.5):
# - ego rear axle at s = 3.0 m (x = -4.0), front bumper at s = 3.26 m: it crosses stop_w_eb at
#   0.5 s and stop_e_eb at 10.5 s, both on green, and would reach the violator's lane (its
#   west side, x = 2.615) at 12.7 s.
# - the violator waits at s = 1.0 m of east_ns (y = -3.5). The ego's rear axle comes within
#   3.9 m of it at about 8.1 s (x = 0.05); accelerating at 1 m/s^2 to 0.9 m/s (0.9 s, 0.4 m) it
#   crosses its stop line (y = -1.0) at 11.1 s, on red, and enters x_east's square at 11.4 s;
#   it is across the ego's lane centre at 11.6 s, when the ego's front bumper is 0.5 m short of
#   it (a time to contact of 1 s), and out of the square at 13.4 s, while the ego's light is
#   still green.
# - 20 s: the ego drives on towards the east end of the avenue.
name: red_light
world: ../worlds/mocam_city.yaml
physical: ../worlds/mocam_city.physical.yaml
duration_s: 20
seed: 1
ego:
  start: {road: main_ew, lane: 0, s_m: 3.0}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: main_ew, lane: 0}
agents:
  - id: violator
    kind: vehicle
    start: {road: east_ns, lane: 0, s_m: 1.0}
    speed_mps: 0.0
    obeys_lights: false
    events:
      - id: run_the_red
        when: {ego_distance_below_m: 3.9}
        do: {set_speed_mps: 0.9, accel_mps2: 1.0}
