# svr_policy (services/policy). Paths are relative to this file.
scenario: ../scenarios/cut_in.yaml   # the route and cruise speed
driver: expert                       # expert | cruise (blind to obstacles and lights) | cil | teleop
rate_hz: 20
route_command_rate_hz: 10
announce_distance_m: 1.5
