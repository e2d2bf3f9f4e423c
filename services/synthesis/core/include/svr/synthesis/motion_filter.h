#pragma once

// The motion-aware adaptive filter (MAAF) of the paper (Sec. IV-B, the RoI problem (RoI)):
// predict the vehicle's path over a horizon of H steps from its latest actions with the
// Ackermann (kinematic bicycle) model, project the path into the camera image, centre a
// region of interest on it and drop the correspondences outside.
//
//   o* = argmin_o sum_{h=0}^{H-1} || f_proj(s_{t+h}) - o ||^2 = mean of the projected points,
//
// the RoI is the parallelogram { g : G g <= d } (l = 4 edges) of constant area centred at o*:
// a square (or a rectangle of RoiAspect) whose vertical sides are sheared to follow the
// projected path, so that its interior angle varies with the steering and its area does not.
//
// Frames: base B at the rear-axle centre (x forward, y left, z up; svr/vehicle/bicycle.h),
// the ground at z = ground_z_in_base_m in B; camera C = B * X_base_camera, the ROS optical
// frame (z forward, x right, y down).

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

#include "svr/geometry/camera_intrinsics.h"
#include "svr/synthesis/correspondence.h"

namespace svr::synthesis {

/// The real camera as synthesis sees it: the one intrinsics type (plumb-bob distortion in ROS
/// order; by default 320 x 240 px, fx = fy = 228.5 px, no distortion) and its mount on the
/// base (what its CameraInfo and the robot's tf give).
struct MountedCamera : geometry::CameraIntrinsics {
  MountedCamera() {
    width = 320;
    height = 240;
    fx = fy = 228.5;
    cx = 159.5;
    cy = 119.5;
  }
  Eigen::Isometry3d X_base_camera = Eigen::Isometry3d::Identity();

  /// Pixel of @p p_camera_point (in C); nullopt if it is not in front of the camera (z <= 1 cm).
  std::optional<cv::Point2f> Project(const Eigen::Vector3d& p_camera_point) const;
  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// One action of the vehicle: the speed it drives at and its bicycle steer angle.
struct DriveAction {
  double speed_mps = 0;  ///< m/s along base x
  double steer_rad = 0;  ///< bicycle steer angle, positive turns left
};

struct MotionFilterConfig {
  int horizon_steps = 10;       ///< H >= 1
  double step_s = 0.2;          ///< s, > 0: time between predicted states
  /// m, > 0: the path covers at least this distance, so that a slow or stopped vehicle still
  /// looks at the stretch just ahead of it (the speed of the prediction is raised to it).
  double min_lookahead_m = 1.0;
  /// m, >= 0: the path starts this far ahead of the rear axle; the camera sees the ground
  /// only some distance ahead of its mount (the LIMO's from about 0.34 m).
  double start_ahead_m = 0.4;
  double wheelbase_m = 0.2;     ///< L, m, > 0 (svr::vehicle::VehicleParams: LIMO 0.2 m)
  double ground_z_in_base_m = 0;  ///< m: the ground plane in B
  /// (0, 1]: RoI area over image area (constant). 0.45 on the LIMO camera (a square of 186 px
  /// at 320 x 240) reaches from the nearest visible ground to above the horizon; at 0.3 the
  /// road just ahead gives the fit too few matches (docs/synthesis.md, "Results").
  double roi_area_fraction = 0.45;
  double roi_aspect = 1.0;         ///< > 0: RoI width over height (1 = the paper's square)
  double max_shear_rad = 0.9;      ///< [0, 1.4]: largest lean of the RoI's sides from vertical

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// The region of interest, G g <= d with the four rows of G the parallelogram's edge normals.
struct MotionRoi {
  cv::Point2f center;                      ///< o*, px
  double width_px = 0;                     ///< along image x, at every row
  double height_px = 0;                    ///< along image y
  double shear_rad = 0;                    ///< lean of the sides from vertical, + = top right
  std::array<cv::Point2f, 4> corners{};    ///< bottom-left, bottom-right, top-right, top-left
  std::vector<cv::Point2f> projected_path;  ///< f_proj(s_{t+h}) of the states in front

  bool Contains(const cv::Point2f& pixel) const;
};

/// The predicted rear-axle states s_{t+h}, h = 0..H-1, in the base frame at t (x, y, yaw),
/// under @p actions: action h drives step h; the last one is held when there are fewer than H
/// (a single action = the latest one held). Exact arcs of curvature tan(steer) / L.
/// @throws std::invalid_argument for an empty list or a non-finite action.
std::vector<Eigen::Vector3d> PredictPath(const std::vector<DriveAction>& actions,
                                         const MotionFilterConfig& config);

/// The RoI of the predicted path; nullopt if no predicted point lies in front of the camera.
/// @throws std::invalid_argument as PredictPath or for an invalid config / camera.
std::optional<MotionRoi> ComputeMotionRoi(const std::vector<DriveAction>& actions,
                                          const MountedCamera& camera,
                                          const MotionFilterConfig& config);

/// The correspondences whose real-image point lies inside @p roi, in their order.
Correspondences KeepInsideRoi(const Correspondences& matches, const MotionRoi& roi);

}  // namespace svr::synthesis
