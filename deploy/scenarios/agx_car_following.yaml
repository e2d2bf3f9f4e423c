# Car following (NHTSA pre-crash typology: lead vehicle stopped), on agx_indoor. Format:
# docs/worlds.md ("Scenarios").
#
# The ego drives counter-clockwise in the outer lane (lane 0) of the loop at 0.5 m/s behind a
# slower lead car (0.35 m/s) in the same lane. The lead meets light_east red, stops at
# stop_east and waits about 6 s; the ego has to stop behind it. On green (8 s) the lead drives
# on round the east curve and the ego follows it.
#
# Why the numbers (agx_indoor: lane 0 is 13.63 m long and starts at (0, -1.425), so on the
# south straight its s is x for x >= 0 and 13.63 + x for x < 0; stop_east at x = 1.2;
# light_east red 0..8 s, green 8..16 s, yellow 16..18 s):
# - ego rear axle at s = 12.83 m (x = -0.8), front bumper at x = -0.54; lead centre at s = 0.3 m
#   (x = 0.3, bumpers at 0.14 and 0.46): 0.68 m between them, closing at 0.15 m/s.
# - the lead's front would reach the line after (1.2 - 0.46) / 0.35 = 2.1 s, in the red: it
#   stops 5 cm before it at about 2.2 s and waits for the green at 8 s. (The runner only
#   plans stops at lines ahead of an agent's starting s, so the lead starts east of s = 0.)
# - the ego closes the 0.68 m gap in under 2 s and has to stop behind the waiting lead.
# - 30 s: both drive on, through the east curve and along the north straight (about 8 m).
name: agx_car_following
world: ../worlds/agx_indoor.yaml
physical: ../worlds/agx_indoor.physical.yaml
duration_s: 30
seed: 1
ego:
  start: {road: loop, lane: 0, s_m: 12.83}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: loop, lane: 0}
agents:
  - id: lead
    kind: vehicle
    start: {road: loop, lane: 0, s_m: 0.3}
    speed_mps: 0.35
    obeys_lights: true
