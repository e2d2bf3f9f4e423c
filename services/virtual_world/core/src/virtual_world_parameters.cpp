#include "svr/virtual_world/virtual_world_parameters.h"

#include "svr/virtual_world/virtual_world_node_config.h"

namespace svr::virtual_world {
namespace {

const std::vector<ParameterDoc> kDocs = {
    {"virtual_world.scenario", "scenario file whose world is the twin, relative to this file"},
    {"virtual_world.tick_rate_hz", "rate the scenario's agents, lights and monitor are stepped at, Hz"},
    {"virtual_world.ego.length_m", "the ego's body length for collisions and time to collision, m"},
    {"virtual_world.ego.width_m", "its width, m"},
    {"virtual_world.ego.height_m", "its height, m"},
    {"virtual_world.ego.footprint_center_offset_m", "footprint centre ahead of the rear axle, m"},
    {"virtual_world.lidar.enabled", "render the virtual lidar"},
    {"virtual_world.lidar.preset", "spinning16 (the robot's lidar) or planar2d; rendered without noise or dropout"},
    {"virtual_world.lidar.mount.x_m", "lidar mount in the base frame (X_base_lidar): x, m; default the robot's"},
    {"virtual_world.lidar.mount.y_m", "... y, m"},
    {"virtual_world.lidar.mount.z_m", "... z, m"},
    {"virtual_world.lidar.mount.yaw_deg", "... yaw, deg (the mount has no roll or pitch)"},
    {"virtual_world.lidar.horizontal_samples", "columns per revolution, overriding the preset"},
    {"virtual_world.lidar.rate_hz", "scan rate of the preset, Hz (renders follow the real scans' stamps)"},
    {"virtual_world.lidar.min_range_m", "nearest return, m"},
    {"virtual_world.lidar.max_range_m", "farthest return, m"},
    {"virtual_world.lidar.threads", "ray-casting threads; 0 = all cores"},
    {"virtual_world.camera.enabled", "render the virtual camera (RGB, depth, instances)"},
    {"virtual_world.camera.width", "the real camera's image width, px"},
    {"virtual_world.camera.height", "its image height, px"},
    {"virtual_world.camera.fx", "its focal length along x, px"},
    {"virtual_world.camera.fy", "its focal length along y, px"},
    {"virtual_world.camera.cx", "its principal point x, px"},
    {"virtual_world.camera.cy", "its principal point y, px"},
    {"virtual_world.camera.mount.x_m",
     "camera mount in the base frame, looking forward: x, m; giving mount replaces the robot camera's mount"},
    {"virtual_world.camera.mount.y_m", "... y, m"},
    {"virtual_world.camera.mount.z_m", "... z, m"},
    {"virtual_world.camera.mount.pitch_down_deg",
     "... tilt below the horizon, deg (0 when mount leaves it out: the robot's 8.594 deg holds only without mount)"},
    {"virtual_world.camera.near_m", "near clipping distance, m"},
    {"virtual_world.camera.far_m", "far clipping distance, m"},
    {"virtual_world.camera.shadows", "render shadows"},
    {"virtual_world.camera.threads", "rendering threads; 0 = all cores"},
    {"virtual_world.camera.overscan_px",
     "margin rendered beyond the real image on every side, so synthesis has objects at the border "
     "(docs/synthesis.md, Overscan), px"},
    {"virtual_world.static_map.density_m", "point spacing of the twin's static map (side of the thinning cube), m"},
    {"virtual_world.static_map.max_points", "cap on the static map's points"},
    {"virtual_world.static_map.viewpoint_spacing_m", "distance between the viewpoints it is sampled from, along each lane, m"},
    {"virtual_world.static_map.viewpoint_height_m", "viewpoint height above the ground, m"},
    {"virtual_world.static_map.nominal_range_m", "range at which rays are density_m apart, m"},
    {"virtual_world.static_map.max_range_m", "farther surfaces are not sampled, m"},
    {"virtual_world.static_map.min_elevation_deg", "lowest ray elevation, deg"},
    {"virtual_world.static_map.max_elevation_deg", "highest ray elevation, deg"},
    {"virtual_world.static_map.max_rays_per_viewpoint", "upper bound on rays per viewpoint (the angular step widens)"},
    {"virtual_world.static_map.threads", "sampling threads; 0 = all cores (the map does not depend on it)"},
    {"virtual_world.pose_buffer.extrapolation_horizon_s", "longest time past the newest ego pose a render extrapolates to, s"},
    {"virtual_world.pose_buffer.history_s", "ego poses older than the newest by more than this are dropped, s"},
    {"virtual_world.pose_buffer.max_samples", "most ego poses kept"},
    {"virtual_world.passthrough.rate_hz", "passthrough pose outputs per second; 0 = every ground-truth sample, Hz"},
    {"virtual_world.passthrough.position_noise_m", "std dev of the noise added to x and y each, m"},
    {"virtual_world.passthrough.yaw_noise_deg", "std dev of the noise added to the yaw, deg"},
    {"virtual_world.passthrough.latency_s", "delay before a pose is released (it keeps its stamp), s"},
    {"virtual_world.passthrough.seed", "seed of the passthrough noise"},
    {"virtual_world.passthrough.X_virtual_physical.x_m",
     "with node.passthrough_calibration config: the physical world in the twin (p_V = X_virtual_physical p_P), x, m"},
    {"virtual_world.passthrough.X_virtual_physical.y_m", "... y, m"},
    {"virtual_world.passthrough.X_virtual_physical.yaw_deg", "... yaw, deg"},
    {"virtual_world.passthrough.X_virtual_physical_matrix",
     "the same calibration as 16 numbers, a row-major 4x4 rigid transform; instead of X_virtual_physical"},
    {"node.ego_pose", "passthrough (ground truth through the calibration) or colocation (/svr/coloc/virtual_pose)"},
    {"node.passthrough_calibration",
     "ground_truth (the sim's true offset) or config (virtual_world.passthrough.X_virtual_physical)"},
    {"node.render_lidar", "render a virtual scan at each real scan's stamp (needs virtual_world.lidar.enabled)"},
    {"node.render_camera", "render a virtual frame at each real frame's stamp (needs virtual_world.camera.enabled)"},
    {"node.publish_static_map", "sample and publish the twin's static surfaces at start"},
    {"node.exit_when_finished", "exit once the scenario is over"},
    {"node.progress_period_s", "scenario time between progress lines in the log, s"},
    {"node.min_progress_m",
     "route progress a run needs to pass (besides no collision, no road exit, no missed turn), m"},
};

}  // namespace

const std::vector<ParameterDoc>& VirtualWorldParameterDocs() { return kDocs; }

ParameterTableSpec VirtualWorldParameterTable() {
  return {"virtual_world",
          {{"deploy/config/virtual_world.yaml", ""},
           {"deploy/config/virtual_world.calibration.yaml",
            "where the file has these sections: a configured passthrough calibration, the ego's body, the sensor mounts"},
           {"deploy/config/virtual_world.calibration_matrix.yaml", "with the calibration given as a matrix"}},
          [](const ConfigNode& root) { VirtualWorldNodeConfig::FromConfig(root); },
          kDocs};
}

}  // namespace svr::virtual_world
