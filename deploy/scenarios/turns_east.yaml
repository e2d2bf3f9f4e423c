# Turns east: the second target route of the paper's Table II protocol (each route is driven
# six times), on mocam_city: turns.yaml turned by 180 degrees about the world's centre, with
# a right and a left turn at intersections and no other traffic. Format: docs/worlds.md
# ("Scenarios").
#
# The ego starts west in lane 2 of the avenue main_ew (the inner westbound lane, y = 0.225),
# turns right at x_east into east_ns lane 0 (northbound, x = 2.725), drives north to the ring
# and turns left at the T junction t_northeast into the ring's lane 0 (counter-clockwise:
# westbound on the north side), then follows the ring. The geometry mirrors turns.yaml's
# (the curbs and intersections are symmetric about the origin); the lights are not: light_e_wb
# (offset 7 s) is red when the ego reaches stop_e_wb (x = 3.5) at about 3.7 s, so the route
# starts with a wait at a red light.
name: turns_east
world: ../worlds/mocam_city.yaml
physical: ../worlds/mocam_city.physical.yaml
duration_s: 45
seed: 1
ego:
  start: {road: main_ew, lane: 2, s_m: 1.4}
  speed_mps: 0.5
  target_speed_mps: 0.5
  route:
    - {road: main_ew, lane: 2}
    - {road: east_ns, lane: 0}
    - {road: ring, lane: 0}
