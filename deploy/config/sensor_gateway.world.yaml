# svr_sensor_gateway (services/sensor_gateway) driving the sim on a world file with a start
# pose instead of a scenario: the keys deploy/config/sensor_gateway.yaml does not reach. Every
# other key keeps its default (see that file). Paths are relative to this file.
source: sim
arbitration:
  mode: auto_expert
sim:
  world: ../worlds/agx_indoor.yaml
  physical: ../worlds/agx_indoor.physical.yaml    # "" = drive in the twin itself
  initial_pose: {x: 0, y: -1.425, yaw_deg: 0}     # the start of lane 0, heading east
