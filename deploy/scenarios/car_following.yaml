# Car following (NHTSA pre-crash typology: lead vehicle stopped), on mocam_city. Format:
# docs/worlds.md ("Scenarios").
#
# The ego drives east in lane 0 of the avenue main_ew from near its west end at 0.5 m/s behind
# a slower lead car (0.4 m/s) in the same lane, and closes up on it. Both pass x_west on green.
# The lead then meets x_east's light (light_e_eb) turning yellow, brakes to a stop at its stop
# line and waits there about 10 s through the red; the ego has to stop behind it. On green the
# lead drives on and the ego follows it through x_east.
#
# Why the numbers (mocam_city: stop_w_eb at s = 3.5 m, stop_e_eb at s = 8.5 m along main_ew;
# light_w_eb green 0..5 s; light_e_eb green 9..14 s, yellow 14..16 s, red 16..25 s, green from
# 25 s; the lanes' s equals the avenue's, x = s - 7):
# - ego rear axle at s = 1.4 m (front bumper 0.26 m ahead, s = 1.66 m); lead centre at s = 2.5 m
#   (bumpers at 2.34 and 2.66 m): 0.68 m between them, closing at 0.1 m/s, so the ego is
#   following within 4 s.
# - the lead's front crosses stop_w_eb after (3.5 - 2.66) / 0.4 = 2.1 s, the ego's about 3.8 s,
#   both on green.
# - the lead's front would reach stop_e_eb after (8.5 - 2.66) / 0.4 = 14.6 s, in the yellow: it
#   stops 5 cm before the line (the runner's margin) at about 14.7 s and waits for the green at
#   25 s. A lead at 0.4 m/s falls behind the green wave that x_east's offset gives 0.5 m/s.
# - 30 s leaves 5 s of green for both to drive through x_east.
name: car_following
world: ../worlds/mocam_city.yaml
physical: ../worlds/mocam_city.physical.yaml
duration_s: 30
seed: 1
ego:
  start: {road: main_ew, lane: 0, s_m: 1.4}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: main_ew, lane: 0}
agents:
  - id: lead
    kind: vehicle
    start: {road: main_ew, lane: 0, s_m: 2.5}
    speed_mps: 0.4
    obeys_lights: true
