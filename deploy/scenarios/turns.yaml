# Turns: a route with a right and a left turn at intersections, on mocam_city, for the
# high-level commands of conditional imitation learning (left / right / straight) and the
# missed-turn count of the paper's Table II. No other traffic. Format: docs/worlds.md
# ("Scenarios").
#
# The ego starts east in lane 1 of the avenue main_ew (the inner eastbound lane), turns right
# at x_west into west_ns lane 1 (southbound), drives south to the ring and turns left at the
# T junction t_southwest into the ring's lane 0 (counter-clockwise: eastbound on the south
# side), then follows the ring straight through t_southeast and t_east.
#
# Why the numbers (mocam_city: lanes 0.45 m, the LIMO turns on at least 0.46 m at full lock):
# - a right turn from a curb lane into a curb lane would need a radius under 0.4 m to keep the
#   ego's inner side on the paving round the block's sharp corner; from the avenue's inner
#   lane (y = -0.225) into west_ns lane 1 (x = -2.725) the connector is a 0.675 m quarter
#   circle inside x_west's square (x = -3.4 .. -1.6), clear of the corner at (-2.95, -0.9).
# - the left turn at t_southwest (square x = -3 .. -2, y = -5 .. -4) from x = -2.725 into the
#   ring's outer lane (y = -4.725) is a 0.725 m quarter circle.
# - ego rear axle at s = 1.4 m (x = -5.6), front bumper at x = -5.34: it crosses stop_w_eb
#   (x = -3.5) at about 3.7 s, in light_w_eb's green (0..5 s).
# - 40 s at 0.5 m/s: about 2.5 m to the turn, 4 m down west_ns, then about 12 m of the ring.
name: turns
world: ../worlds/mocam_city.yaml
physical: ../worlds/mocam_city.physical.yaml
duration_s: 40
seed: 1
ego:
  start: {road: main_ew, lane: 1, s_m: 1.4}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: main_ew, lane: 1}
    - {road: west_ns, lane: 1}
    - {road: ring, lane: 0}
