# svr_synthesis (services/synthesis): virtual objects composited into the real camera image.
# Every key is optional and unknown keys are rejected; the values below are the defaults the
# code has, written out so an operator sees them.
node:
  speed_source: virtual_odom  # virtual_odom (/svr/coloc/virtual_odom) | wheel_odom (/svr/real/wheel_odom)
  max_steer_rad: 0.4084       # DriveStatus.steer (applied, [-1, 1]) times this = bicycle steer angle (LIMO)
  action_max_age_s: 0.5       # older steer / speed: MAAF predicts the path from standing still
  objects: obstacles          # obstacles (instances listed on /svr/virtual/obstacles) | min_instance
  min_instance: 1             # with objects: min_instance, every instance id >= this is pasted
  use_camera_info: true       # intrinsics from /svr/real/camera/camera_info once it arrives
  camera_mount: {x: 0.12, y: 0, z: 0.16, pitch_down_deg: 8.594}  # X_base_camera (svr::sim::RobotCamera)
  progress_period_s: 5
pairing:
  max_offset_s: 0.033         # largest |t_real - t_virtual| of a pair: half the 15 Hz camera period
  max_pending: 8
synthesis:
  matcher: nc                 # none | sift_bf | kaze_bf | ecc | nc
  use_motion_filter: true     # MAAF: the matcher works inside the RoI of the predicted path
  exclude_object_matches: true  # matches on the virtual objects (absent from the real image) are dropped
  object_match_margin_px: 6   # ... and within this many px of them
  depth_warp: false           # each object warped by the camera motion (PnP on the virtual depth) and its depth
  camera_motion:              # of depth_warp (docs/synthesis.md, "Depth warp")
    reprojection_threshold_px: 2.0
    min_inliers: 15
    max_depth_m: 30.0
    max_translation_m: 0.25
    max_rotation_rad: 0.087
    max_fallback_age_frames: 10
  camera: {width: 320, height: 240, fx: 228.5, fy: 228.5, cx: 159.5, cy: 119.5}
  motion_filter:
    horizon_steps: 10
    step_s: 0.2
    min_lookahead_m: 1.0
    start_ahead_m: 0.4
    wheelbase_m: 0.2
    roi_area_fraction: 0.45   # the RoI's constant area over the image's
    roi_aspect: 1.0
    max_shear_rad: 0.9
  transform:
    model: homography         # homography | similarity: for matches from the whole image
    roi_model: similarity     # for matches MAAF confined to its RoI (docs/synthesis.md)
    reprojection_threshold_px: 2.0
    min_inliers: 15
    max_fallback_age_frames: 10
  compositor:
    feather_px: 1.5
    match_exposure: false
