#pragma once

// The real camera as the synthesis service knows it: its intrinsics as configured until a
// CameraInfo says otherwise, the size every incoming image must have, and an update for the
// worker's Synthesizer when the intrinsics changed.

#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "svr/synthesis/motion_filter.h"

namespace svr::synthesis {

/// "320x240, fx 228.5 fy 228.5 cx 159.5 cy 119.5": what a CameraInfo can change.
std::string DescribePinhole(const MountedCamera& camera);

/// True if @p a and @p b have the same size, focal lengths and principal point (distortion and
/// mount are not compared: a CameraInfo update keeps them).
bool SamePinhole(const MountedCamera& a, const MountedCamera& b);

/// @throws std::invalid_argument "<what> is WxH, the camera WxH" unless @p image is of
///   @p camera's size.
void RequireRealImageSize(const cv::Mat& image, const cv::Size& camera, const std::string& what);

/// @throws std::invalid_argument "<what>: <OverscanOf's reason> (the camera's)" unless
///   @p image is of @p camera's size or larger by an overscan margin (OverscanOf).
void RequireVirtualImageSize(const cv::Mat& image, const cv::Size& camera, const std::string& what);

class RealCamera {
 public:
  /// @p configured: the intrinsics until Receive() changes them (not validated here: the
  /// Synthesizer built with them validates them).
  explicit RealCamera(const MountedCamera& configured);

  /// Takes @p received if its pinhole differs from the current one (SamePinhole); the worker
  /// then finds it in TakeUpdate().
  /// @returns true if the intrinsics changed.
  /// @throws std::invalid_argument if @p received differs and fails Validate() (nothing changes).
  bool Receive(const MountedCamera& received);

  /// The intrinsics received last changed to, once; nullopt if none since the last call.
  std::optional<MountedCamera> TakeUpdate();

  const MountedCamera& intrinsics() const { return intrinsics_; }
  /// The size of the real images: width x height of intrinsics().
  cv::Size image_size() const { return {intrinsics_.width, intrinsics_.height}; }

 private:
  MountedCamera intrinsics_;
  std::optional<MountedCamera> update_;
};

}  // namespace svr::synthesis
