#pragma once

// A ray-cast camera: pinhole intrinsics with plumb-bob distortion, one ray per pixel, producing
// an RGB image (Lambert shading under the world's sun, hard shadows, material patterns, then
// the world's camera effects), a depth image and an instance-id image.
//
// Frames: base B (the vehicle, placed by X_world_base); camera C = B * X_base_camera is the
// ROS optical frame: z forward along the optical axis, x right, y down in the image. A point
// p_C with z > 0 projects to pixel (u, v) = (fx x_d + cx, fy y_d + cy), where (x_d, y_d) is
// the plumb-bob distortion (ROS CameraInfo "plumb_bob", OpenCV's 5-parameter model) of
// (x, y) = (p_C.x / p_C.z, p_C.y / p_C.z):
//   r^2 = x^2 + y^2,  radial = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
// Pixel centres are at integer (u, v), as in OpenCV and ROS; pixel (u, v) is column u, row v.
//
// Rendering: each pixel's ray is precomputed once by inverting the distortion (Newton's method
// to ~1e-12 in normalised coordinates). A pixel shows the nearest surface along it with depth
// in [near_m, far_m]. Colour (linear RGB) = albedo * (e + (1 - e) shade), shade = ambient +
// (1 - ambient) max(0, n.s) v, with albedo the material's pattern at the hit, e its emission,
// n the surface normal facing the camera, s the unit vector towards the sun and v = 0 if a
// shadow ray towards the sun hits anything, else 1.
// Pixels that hit nothing show the sky colour. The world's CameraEffects then apply in order:
// exposure gain (on linear colour), Gaussian blur, gamma (c^(1/gamma)), additive Gaussian noise
// (in [0, 1] units), and the result is quantised to 8 bits (255 = 1.0; no other tone curve, so
// a twin's identity effects give linear output). Noise is seeded by (seed, frame_index).

#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <opencv2/core/mat.hpp>

#include "svr/geometry/camera_intrinsics.h"
#include "svr/sim/scene.h"

namespace svr::sim {

/// X_base_camera for a camera at @p p_base_camera looking along the base's +x (base z up),
/// tilted down by @p pitch_down_rad: optical z = forward, x = right (-y of the base),
/// y = down.
Eigen::Isometry3d CameraMountLookingForward(const Eigen::Vector3d& p_base_camera,
                                            double pitch_down_rad = 0);

/// The camera: its intrinsics (the one type, svr/geometry/camera_intrinsics.h; by default
/// 320 x 240 px, fx = fy = 277.128 px, a 60 degree horizontal field of view, principal point
/// at the image centre, no distortion) and how it renders.
struct CameraConfig : geometry::CameraIntrinsics {
  CameraConfig() {
    width = 320;
    height = 240;
    fx = fy = 277.128;
    cx = 159.5;
    cy = 119.5;
  }
  /// Pose of the optical frame C in the base frame B; default: at the base origin, looking
  /// forward.
  Eigen::Isometry3d X_base_camera = CameraMountLookingForward(Eigen::Vector3d::Zero());
  double near_m = 0.05;    ///< m, > 0: nearest depth shown
  double far_m = 100;      ///< m, > near_m: farthest depth shown
  bool shadows = true;     ///< cast shadow rays towards the sun
  std::uint64_t seed = 1;  ///< seeds the image noise of CameraEffects
  int threads = 0;         ///< threads casting rays; 0 = all cores. Results do not depend on it.

  /// Throws std::invalid_argument naming the first offending field and its value.
  void Validate() const;
};

/// @p config grown by @p margin_px (>= 0) on every side: the same focal lengths with the
/// principal point moved by the margin, so the central width x height of its image is
/// @p config's image (an overscan render). @throws std::invalid_argument if margin_px < 0.
CameraConfig WithOverscan(CameraConfig config, int margin_px);

/// One rendered frame; all three images are height x width.
struct CameraFrame {
  cv::Mat rgb;        ///< CV_8UC3, R G B channel order (not OpenCV's usual BGR)
  cv::Mat depth;      ///< CV_32FC1, m along the optical axis (z of C); 0 = no surface
  cv::Mat instances;  ///< CV_16UC1, the InstanceId each pixel shows; 0 = sky or nothing
};

class CameraModel {
 public:
  /// Validates @p config (throws std::invalid_argument) and precomputes the pixel rays.
  explicit CameraModel(CameraConfig config);
  ~CameraModel();
  CameraModel(CameraModel&&) noexcept;
  CameraModel& operator=(CameraModel&&) noexcept;

  /// Renders the scene from a base at @p X_world_base. The lighting and camera effects are the
  /// Scene's (copied from its World). @p frame_index selects the noise of this frame: the same
  /// (seed, frame_index), scene and pose give the same frame bit for bit, whatever the number
  /// of threads. Thread-safe (const); concurrent calls share nothing mutable.
  CameraFrame Render(const Scene& scene, const Eigen::Isometry3d& X_world_base,
                     std::uint64_t frame_index = 0) const;

  /// Unit direction of pixel (u, v)'s ray in C; nullopt outside the image or where the
  /// distortion cannot be inverted (beyond the fold of a strongly distorting lens: those
  /// pixels render black with depth 0 and instance 0).
  std::optional<Eigen::Vector3d> PixelRay(int u, int v) const;

  /// Distorted pixel coordinates of @p p_camera_point (in C). Precondition: z > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_camera_point) const;

  /// Number of pixels whose ray could not be computed (see PixelRay).
  int InvalidPixelCount() const;

  const CameraConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::sim
