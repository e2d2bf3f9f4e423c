#include "svr/cil/grad_cam.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "svr/cil/input.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "svr/cil/network_config.h"

namespace svr::cil {

namespace {

std::string Describe(const cv::Mat& image) {
  return std::to_string(image.cols) + " x " + std::to_string(image.rows) + " of type " + cv::typeToString(image.type());
}

void RequireConv(int conv, const char* function) {
  if (conv >= 1 && conv <= kConvCount) return;
  throw std::invalid_argument(std::string(function) + ": convolution " + std::to_string(conv) +
                              " does not exist, expected 1.." + std::to_string(kConvCount));
}

/// The dst -> src affine map (cv::WARP_INVERSE_MAP) from the pixels of an image whose pixel
/// centres lie at input pixel x_in = scale_x * (x + 0.5) - 0.5 (rows alike with scale_y) to the
/// cells of @p grid: u = (x_in - offset) / stride.
cv::Mat ToGrid(const ConvGrid& grid, double scale_x, double scale_y) {
  const double s = 1.0 / grid.stride;
  cv::Mat m = (cv::Mat_<double>(2, 3) << scale_x * s, 0, (0.5 * scale_x - 0.5 - grid.offset) * s,  //
               0, scale_y * s, (0.5 * scale_y - 0.5 - grid.offset) * s);
  return m;
}

/// @p map / max(@p map), or @p map unchanged (all zeros) when its max is not positive. A
/// float division per element, so the peak is exactly 1 (x / x; a multiplication by 1 / max
/// is not).
void NormaliseByMax(cv::Mat& map) {
  double max = 0;
  cv::minMaxLoc(map, nullptr, &max);
  if (max <= 0) return;
  const auto divisor = static_cast<float>(max);
  map.forEach<float>([divisor](float& value, const int*) { value /= divisor; });
}

}  // namespace

const char* ToString(GradCamTarget target) {
  switch (target) {
    case GradCamTarget::kBrake:
      return "brake";
    case GradCamTarget::kThrottle:
      return "throttle";
    case GradCamTarget::kSteer:
      return "steer";
  }
  return "unknown";
}

GradCamTarget GradCamTargetFromString(const std::string& name) {
  for (const GradCamTarget target : {GradCamTarget::kBrake, GradCamTarget::kThrottle, GradCamTarget::kSteer}) {
    if (name == ToString(target)) return target;
  }
  throw std::invalid_argument("Grad-CAM target '" + name + "' is not one of brake, throttle, steer");
}

ConvGrid ConvGridOf(int conv) {
  RequireConv(conv, "ConvGridOf");
  // Unpadded convolutions: each shrinks the grid by kernel - 1 and moves cell 0's centre by
  // (kernel - 1) / 2 cells of the layer below.
  ConvGrid grid;
  grid.height = kInputHeight;
  grid.width = kInputWidth;
  grid.stride = 1;
  grid.offset = 0;
  grid.receptive_field = 1;
  for (int i = 0; i < conv; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int kernel = kConvKernels[k];
    const int stride = kConvStrides[k];
    grid.height = (grid.height - kernel) / stride + 1;
    grid.width = (grid.width - kernel) / stride + 1;
    grid.offset += 0.5 * (kernel - 1) * grid.stride;
    grid.receptive_field += (kernel - 1) * grid.stride;
    grid.stride *= stride;
  }
  return grid;
}

void GradCamConfig::Validate() const { RequireConv(conv, "GradCamConfig"); }

struct GradCam::Impl {
  std::shared_ptr<CilNetworkImpl> network;
};

GradCam::GradCam(const std::string& model_path) : impl_(std::make_unique<Impl>()) {
  impl_->network = LoadModel(model_path).ptr();
}

GradCam::GradCam(std::shared_ptr<CilNetworkImpl> network) : impl_(std::make_unique<Impl>()) {
  if (!network) throw std::invalid_argument("GradCam: the network is null");
  impl_->network = std::move(network);
}

GradCam::~GradCam() = default;
GradCam::GradCam(GradCam&&) noexcept = default;
GradCam& GradCam::operator=(GradCam&&) noexcept = default;

GradCamResult GradCam::Compute(const cv::Mat& rgb_camera, double speed_mps, Command command,
                               const GradCamConfig& config) {
  config.Validate();
  CilNetworkImpl& network = *impl_->network;
  const cv::Mat input = CropAndResize(rgb_camera);
  const torch::Tensor image = ImageTensor({input});
  const torch::Tensor speed = SpeedTensor({speed_mps}, network.config());

  // Step 1: eval mode (what drives), put back afterwards; autograd on even if the caller
  // turned it off, since the weights come from the gradient.
  const bool was_training = network.is_training();
  network.eval();
  const torch::AutoGradMode autograd(true);
  CilActivationOutput forward;
  try {
    forward = network.forward_with_activation(image, speed, config.conv);
  } catch (...) {
    network.train(was_training);
    throw;
  }
  network.train(was_training);

  const int action = config.target == GradCamTarget::kBrake      ? kBrake
                     : config.target == GradCamTarget::kThrottle ? kThrottle
                                                                 : kSteer;
  // The target's score before its output activation (file comment, step 1).
  const int branch = BranchIndex(command);
  torch::Tensor score = forward.raw_actions[0][branch][action];
  if (config.target == GradCamTarget::kSteer) score = score.abs();
  double target_value = forward.output.actions[0][branch][action].item<double>();
  if (config.target == GradCamTarget::kSteer) target_value = std::abs(target_value);

  // Steps 2 and 3 (Selvaraju et al. eqs. 1, 2).
  const torch::Tensor activation = forward.activation[0];  // [C, H, W]
  const torch::Tensor gradient = torch::autograd::grad({score}, {forward.activation})[0][0];
  const torch::Tensor weights = gradient.mean({1, 2}, /*keepdim=*/true);  // [C, 1, 1]
  const torch::Tensor cam = torch::relu((weights * activation).sum(0)).detach().contiguous();  // [H, W]

  const ConvGrid grid = ConvGridOf(config.conv);
  GradCamResult result;
  result.target_value = target_value;
  result.layer_map = cv::Mat(grid.height, grid.width, CV_32FC1);
  std::memcpy(result.layer_map.data, cam.data_ptr<float>(), sizeof(float) * static_cast<std::size_t>(cam.numel()));
  cv::minMaxLoc(result.layer_map, nullptr, &result.peak);

  // Step 4: bilinear between the cells' receptive-field centres, the border cell repeated
  // beyond them. The camera's pixel centres map onto the input through INTER_AREA's boxes:
  // x_in = (x_cam + 0.5) / 1.6 - 0.5, y_in = (y_cam - 40 + 0.5) / 2 - 0.5 (the
  // crop's rows first, then placed at row 40).
  cv::warpAffine(result.layer_map, result.input_map, ToGrid(grid, 1.0, 1.0), cv::Size(kInputWidth, kInputHeight),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  constexpr double kScaleX = static_cast<double>(kInputWidth) / kCropWidth;
  constexpr double kScaleY = static_cast<double>(kInputHeight) / kCropHeight;
  cv::Mat crop_map;
  cv::warpAffine(result.layer_map, crop_map, ToGrid(grid, kScaleX, kScaleY), cv::Size(kCropWidth, kCropHeight),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  result.camera_map = cv::Mat::zeros(kCameraHeight, kCameraWidth, CV_32FC1);
  crop_map.copyTo(result.camera_map(cv::Rect(kCropLeft, kCropTop, kCropWidth, kCropHeight)));

  // Step 5.
  NormaliseByMax(result.input_map);
  NormaliseByMax(result.camera_map);
  return result;
}

cv::Mat RenderOverlay(const cv::Mat& rgb_camera, const cv::Mat& map, double map_weight) {
  if (rgb_camera.type() != CV_8UC3 || map.type() != CV_32FC1 || rgb_camera.size() != map.size()) {
    throw std::invalid_argument("RenderOverlay: expected a CV_8UC3 image and a CV_32FC1 map of one size, got image " +
                                Describe(rgb_camera) + " and map " + Describe(map));
  }
  if (!(map_weight >= 0.0 && map_weight <= 1.0)) {
    throw std::invalid_argument("RenderOverlay: map weight " + std::to_string(map_weight) + " is not in [0, 1]");
  }
  cv::Mat levels;
  map.convertTo(levels, CV_8UC1, 255.0);  // saturates: values outside [0, 1] clip to 0 / 255
  cv::Mat colour;
  cv::applyColorMap(levels, colour, cv::COLORMAP_JET);  // BGR
  cv::cvtColor(colour, colour, cv::COLOR_BGR2RGB);
  cv::Mat overlay;
  cv::addWeighted(rgb_camera, 1.0 - map_weight, colour, map_weight, 0.0, overlay);
  return overlay;
}

}  // namespace svr::cil
