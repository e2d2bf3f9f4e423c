#pragma once

// Grad-CAM (Selvaraju et al. 2017, "Grad-CAM: Visual Explanations from Deep Networks via
// Gradient-based Localization", eqs. 1 and 2) of the CIL network: which part of the camera
// image an output of the command's branch depends on. The paper's feature-map figure ("the
// activation map of IL in the car-following scenario") is GradCam::Compute's map of the brake
// drawn by RenderOverlay. No torch in this header (the network is taken by model path or as
// an opaque handle); the implementation includes it.
//
// Compute, for one image:
//   1. CropAndResize (svr/cil/input.h) -> the network in eval mode -> the activation A of
//      convolution `conv` after its ReLU, [C, H, W], and the target's score y: the command
//      branch's brake or throttle before its sigmoid, or |steer| before its tanh. Before the
//      activation as the paper's class score before the softmax: the map's direction is the
//      same (the activations are monotonic, their slope a positive factor that step 5 divides
//      out), but a confident brake's sigmoid rounds to 1 in float and its gradient to 0.
//   2. alpha_k = (1 / HW) sum_ij dy / dA_k[i, j]                     (eq. 1, by autograd)
//   3. L = ReLU(sum_k alpha_k A_k), H x W                             (eq. 2)
//   4. L upsampled bilinearly to the 88 x 200 network input, each cell placed at the centre of
//      its receptive field (ConvGrid: the convolutions are unpadded, so cell (0, 0) sits at
//      input pixel (offset, offset), not at the corner; outside the cells' centres the border
//      cell's value is repeated), and mapped into the 320 x 240 camera image through the crop
//      (rows [40, 216), all columns, shrunk 1.6:1 horizontally and 2:1 vertically). Camera rows
//      outside the crop are 0: the network does not see them.
//   5. Each map divided by its own maximum, so in [0, 1] with 1 at its peak. A map whose
//      maximum is 0 (no positive evidence: every cell's weighted sum <= 0, e.g. an output that
//      does not depend on the image, or a layer whose activations are all 0) stays all zeros;
//      GradCamResult::peak is then 0.
//
// Layer sizes on the 88 x 200 input (ConvGridOf; every cell is 8 input pixels from its
// neighbours from conv 5 on):
//
//   conv   1      2      3      4      5      6      7      8
//   H x W  42x98  40x96  19x47  17x45  8x22   6x20   4x18   2x16
//   field  5      9      13     21     29     45     61     77     (receptive field, input px)
//
// Default layer: conv 6. The paper's (and Grad-CAM's) choice is the last convolution, but
// here its 2 rows sit 8 input pixels apart (rows 38 and 46 of 88, each seeing 77 x 77 px) and
// every one of its 16 columns sees 77 of the 200: the map can say nothing vertically and little
// horizontally. Conv 6 is the deepest with a usable grid (6 x 20, 45 px fields, still after
// three stride-2 stages, so its channels are past edges and colours); conv 8 stays available
// (GradCamConfig::conv) for the paper's exact layer. Measured: on grad_cam_test's network
// trained to brake for a red square, conv 6 put 7.4x the even share of the map on the square,
// conv 8 3.2x.

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "svr/cil/command.h"

namespace svr::cil {

class CilNetworkImpl;

/// The output whose evidence Grad-CAM shows (of the command's branch).
enum class GradCamTarget : std::uint8_t {
  kBrake = 0,     ///< what makes it stop (an obstacle, a red light): the default
  kThrottle = 1,  ///< what makes it go
  kSteer = 2,     ///< |steer|: what makes it turn either way (steer is positive left; the sign is dropped)
};

/// "brake", "throttle", "steer".
const char* ToString(GradCamTarget target);

/// The target named @p name ("brake", "throttle", "steer").
/// @throws std::invalid_argument naming @p name and the accepted names.
GradCamTarget GradCamTargetFromString(const std::string& name);

/// One convolution's output grid on the 88 x 200 input: cell (r, c) is the activation whose
/// receptive field is centred on input pixel (x, y) = (offset + stride c, offset + stride r)
/// and spans receptive_field pixels each way.
struct ConvGrid {
  int height = 0;
  int width = 0;
  int stride = 0;           ///< input pixels between neighbouring cells
  double offset = 0;        ///< input pixel of cell 0's centre (rows and columns alike)
  int receptive_field = 0;  ///< input pixels, square
};

/// The grid of convolution @p conv (1..kConvCount).
/// @throws std::invalid_argument naming @p conv outside 1..kConvCount.
ConvGrid ConvGridOf(int conv);

struct GradCamConfig {
  GradCamTarget target = GradCamTarget::kBrake;
  /// Convolution 1..kConvCount (the state dict's conv1..conv8) whose post-ReLU activation is
  /// used; see the file comment for the default.
  int conv = 6;

  /// @throws std::invalid_argument naming @p conv outside 1..kConvCount.
  void Validate() const;
};

struct GradCamResult {
  /// 240 x 320 CV_32FC1 in [0, 1]: the map on the camera image (0 outside the crop's rows).
  cv::Mat camera_map;
  /// 88 x 200 CV_32FC1 in [0, 1]: the map on the network input.
  cv::Mat input_map;
  /// H x W CV_32FC1 (ConvGridOf(conv)): L of step 3, not normalised.
  cv::Mat layer_map;
  /// max of layer_map; 0 when every map is all zeros.
  double peak = 0;
  /// The target's value (brake, throttle or |steer|) for this image.
  double target_value = 0;
};

/// Not thread-safe: one thread calls Compute (it switches the network to eval mode and back).
class GradCam {
 public:
  /// Loads the model at @p model_path (LoadModel, svr/cil/model_io.h).
  /// @throws svr::ConfigError or ModelFileError as LoadModel.
  explicit GradCam(const std::string& model_path);
  /// Shares @p network (from a CilNetwork holder: `GradCam(network.ptr())`).
  /// @throws std::invalid_argument for a null @p network.
  explicit GradCam(std::shared_ptr<CilNetworkImpl> network);
  ~GradCam();
  GradCam(GradCam&&) noexcept;
  GradCam& operator=(GradCam&&) noexcept;
  GradCam(const GradCam&) = delete;
  GradCam& operator=(const GradCam&) = delete;

  /// The Grad-CAM of @p config's target for camera image @p rgb_camera (320 x 240 CV_8UC3,
  /// RGB), measured speed @p speed_mps and @p command's branch (file comment, steps 1-5). The
  /// network runs in eval mode (batch norm's running statistics, no dropout) and is put back
  /// in the mode it was in.
  /// @throws std::invalid_argument as CropAndResize for an image of another size or type, or
  ///   as GradCamConfig::Validate.
  GradCamResult Compute(const cv::Mat& rgb_camera, double speed_mps, Command command,
                        const GradCamConfig& config = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// How much of the colour-mapped map RenderOverlay blends over the image (the rest is the
/// image): enough to read the heat, with the scene still recognisable under it.
inline constexpr double kOverlayMapWeight = 0.45;

/// @p rgb_camera (CV_8UC3, RGB) with @p map (same size, CV_32FC1 in [0, 1]) drawn over it in
/// OpenCV's JET colormap (0 blue, 1 red), blended with weight @p map_weight in [0, 1]: a new
/// CV_8UC3 RGB image (convert with COLOR_RGB2BGR before cv::imwrite).
/// @throws std::invalid_argument naming the sizes and types when they are not these, or
///   @p map_weight outside [0, 1].
cv::Mat RenderOverlay(const cv::Mat& rgb_camera, const cv::Mat& map, double map_weight = kOverlayMapWeight);

}  // namespace svr::cil
