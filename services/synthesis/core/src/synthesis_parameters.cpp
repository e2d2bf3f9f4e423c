#include "svr/synthesis/synthesis_parameters.h"

#include "svr/synthesis/synthesis_node_config.h"

namespace svr::synthesis {
namespace {

const std::vector<ParameterDoc> kDocs = {
    {"node.speed_source", "MAAF's speed: virtual_odom (/svr/coloc/virtual_odom) or wheel_odom (/svr/real/wheel_odom)"},
    {"node.max_steer_rad", "DriveStatus.steer (applied, in [-1, 1]) times this is the bicycle steer angle, rad"},
    {"node.action_max_age_s", "an older steer or speed: MAAF predicts the path from standing still, s"},
    {"node.objects",
     "the virtual objects pasted: obstacles (the instances /svr/virtual/obstacles lists) or min_instance"},
    {"node.min_instance", "with objects min_instance: every instance id from this one up is pasted"},
    {"node.use_camera_info", "take the intrinsics from /svr/real/camera/camera_info once it arrives"},
    {"node.progress_period_s", "wall time between progress lines in the log, s"},
    {"node.camera_mount.x", "the real camera's optical frame in the base frame (X_base_camera): x, m"},
    {"node.camera_mount.y", "... y, m"},
    {"node.camera_mount.z", "... z, m"},
    {"node.camera_mount.pitch_down_deg", "... tilt below the horizon, deg"},
    {"pairing.max_offset_s", "largest |t_real - t_virtual| of a real and a virtual frame paired, s"},
    {"pairing.max_pending", "frames waiting for their partner, per side; older ones are dropped"},
    {"synthesis.matcher", "image registration: none, sift_bf, kaze_bf, ecc or nc"},
    {"synthesis.use_motion_filter", "MAAF: the matcher works inside the RoI of the predicted path"},
    {"synthesis.exclude_object_matches",
     "drop matches on the virtual objects (they are not in the real image) before MAAF and the fit"},
    {"synthesis.object_match_margin_px", "... and matches within this distance of them, px"},
    {"synthesis.depth_warp",
     "warp each object by the camera motion (PnP on the virtual depth) and its own depth, not by the one "
     "background transform"},
    {"synthesis.camera_motion.reprojection_threshold_px", "with depth_warp: PnP RANSAC's inlier threshold, px"},
    {"synthesis.camera_motion.min_inliers", "fewest PnP inliers for a motion"},
    {"synthesis.camera_motion.max_depth_m", "matches with a virtual point farther than this are left out, m"},
    {"synthesis.camera_motion.max_translation_m", "a larger camera motion is a wrong fit, m"},
    {"synthesis.camera_motion.max_rotation_rad", "... as is a larger rotation, rad"},
    {"synthesis.camera_motion.max_fallback_age_frames", "frames a previous motion may stand in for a refused one"},
    {"synthesis.camera.width", "the real camera's image width until camera_info arrives, px"},
    {"synthesis.camera.height", "its image height, px"},
    {"synthesis.camera.fx", "its focal length along x, px"},
    {"synthesis.camera.fy", "its focal length along y, px"},
    {"synthesis.camera.cx", "its principal point x, px"},
    {"synthesis.camera.cy", "its principal point y, px"},
    {"synthesis.motion_filter.horizon_steps", "predicted states of the path"},
    {"synthesis.motion_filter.step_s", "time between predicted states, s"},
    {"synthesis.motion_filter.min_lookahead_m", "the path covers at least this distance, even when stopped, m"},
    {"synthesis.motion_filter.start_ahead_m", "the path starts this far ahead of the rear axle, m"},
    {"synthesis.motion_filter.wheelbase_m", "wheelbase of the bicycle model, m"},
    {"synthesis.motion_filter.roi_area_fraction", "the RoI's constant area over the image's"},
    {"synthesis.motion_filter.roi_aspect", "RoI width over height (1 = the paper's square)"},
    {"synthesis.motion_filter.max_shear_rad", "largest lean of the RoI's sides from vertical, rad"},
    {"synthesis.transform.model", "homography or similarity: the model fitted to matches from the whole image"},
    {"synthesis.transform.roi_model", "... and to matches MAAF confined to its RoI"},
    {"synthesis.transform.reprojection_threshold_px", "the robust fit's inlier threshold, px"},
    {"synthesis.transform.min_inliers", "fewest inliers for a transform"},
    {"synthesis.transform.max_fallback_age_frames", "frames a previous transform may stand in for a refused one"},
    {"synthesis.compositor.feather_px", "alpha ramps from the object mask's edge to 1 this far inside; 0 = hard edge, px"},
    {"synthesis.compositor.match_exposure", "scale the object's colour by the real over the virtual image's mean"},
};

}  // namespace

const std::vector<ParameterDoc>& SynthesisParameterDocs() { return kDocs; }

ParameterTableSpec SynthesisParameterTable() {
  return {"synthesis",
          {{"deploy/config/synthesis.yaml", ""}},
          [](const ConfigNode& root) { SynthesisNodeConfig::FromConfig(root); },
          kDocs};
}

}  // namespace svr::synthesis
