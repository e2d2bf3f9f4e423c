# svr_colocation (services/colocation) as the LIO + GICP baseline, started from a configured
# pose instead of a scenario's: the keys deploy/config/colocation.yaml does not reach. Every
# other key keeps its default (see that file). Run with -c deploy/config/colocation.lio_gicp.yaml.
node:
  method: lio_gicp
  initial_pose: config        # colocation.initialisation.virtual_pose below
colocation:
  drift_term: false           # as lio_gicp sets it; lets map_alignment.method name the baseline here
  initialisation:
    virtual_pose: {x: 0, y: 0, z: 0, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}   # X_virtual_base at the start
  map_alignment:
    method: gicp              # none | gicp | ndt
    rate_hz: 2                # registrations per second
    max_correspondence_m: 0.5
    ndt_resolution_m: 0.5     # with method ndt
    max_iterations: 30
    target_voxel_m: 0.05      # the static map is thinned to this first
    max_fitness_m2: 0.01      # a worse registration is refused
