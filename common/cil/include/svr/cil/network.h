#pragma once

// The CIL network (Codevilla et al. 2018, carla-simulator/imitation-learning) with CILRS's
// speed-prediction branch, as a libtorch module. Includes torch: only the trainer, the
// inference and the tests include this header (svr/cil/inference.h keeps torch out of the
// policy service's headers).
//
//   image [B, 3, 88, 200] in [0, 1]
//     8 x (conv, no padding -> batch norm -> dropout -> ReLU); channels 32 32 64 64 128 128
//       256 256, kernels 5 then 3, strides 2 1 2 1 2 1 1 1 -> [B, 256, 2, 16]
//     flatten (8192) -> FC 512 -> FC 512 (each FC -> dropout -> ReLU)  = image features
//   speed [B, 1] (m/s / speed_scale_mps) -> FC 128 -> FC 128            = speed features
//   concat(image, speed features) -> FC 512                             = joined features
//   4 command branches (follow lane, left, right, straight), each on the joined features:
//     FC 256 -> FC 256 -> linear 3, then steer tanh in [-1, 1], throttle and brake sigmoid
//     in [0, 1]
//   speed branch on the image features only: FC 256 -> FC 256 -> linear 1 (no activation)
//
// Every width above is CIL's times NetworkConfig::width_multiplier (FCs too, so the reduced
// network is the full one scaled through, not a narrow conv stack feeding 512-wide FCs):
// 6 967 085 parameters at 1 (4.2 M of them in the first image FC), 437 909 at 0.25
// (ParameterCount, tested against the module).
//
// Output activations: CIL's outputs are linear. Bounded ones make every output a command
// svr::gateway's arbiter accepts (|steer| <= 1, throttle and brake in [0, 1]) without a clamp
// that would hide how far off the network is, and the loss then compares like with like.
//
// Parameter names (state dict, .npy export): conv1..conv8, bn1..bn8, image_fc1, image_fc2,
// speed_fc1, speed_fc2, join_fc, branch_follow_lane / branch_left / branch_right /
// branch_straight / branch_speed, each with fc1, fc2, out; e.g. "branch_left.fc2.weight".

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "svr/cil/command.h"
#include "svr/cil/network_config.h"

namespace svr::cil {

/// What the network returns for a batch of B samples.
struct CilOutput {
  /// [B, kCommandCount, kActionCount]: every branch's steer, throttle, brake (branch order
  /// as BranchIndex, action order kSteer, kThrottle, kBrake).
  torch::Tensor actions;
  /// [B, 1]: predicted speed in units of NetworkConfig::speed_scale_mps.
  torch::Tensor speed;
};

/// What CilNetworkImpl::forward_with_activation returns.
struct CilActivationOutput {
  /// [B, C, H, W]: convolution conv_number's output after its ReLU (LayerSizes has C; H x W is
  /// ConvGridOf(conv_number) in svr/cil/grad_cam.h). A leaf tensor that requires grad.
  torch::Tensor activation;
  /// The outputs computed from that activation (as forward's).
  CilOutput output;
  /// [B, kCommandCount, kActionCount]: output.actions before the output activations (steer's
  /// tanh, throttle's and brake's sigmoid). Grad-CAM differentiates these, as Selvaraju et al.
  /// the class score before the softmax: a saturated sigmoid rounds to 1 in float and its
  /// gradient to 0.
  torch::Tensor raw_actions;
};

/// Two FCs (each -> dropout -> ReLU) and a linear output layer: one branch.
class CilBranchImpl : public torch::nn::Module {
 public:
  CilBranchImpl(int inputs, int hidden, int outputs, double fc1_dropout, double fc2_dropout);
  /// [B, inputs] -> [B, outputs], before any output activation.
  torch::Tensor forward(const torch::Tensor& features);

 private:
  torch::nn::Linear fc1_{nullptr};
  torch::nn::Linear fc2_{nullptr};
  torch::nn::Linear out_{nullptr};
  double fc1_dropout_;
  double fc2_dropout_;
};
TORCH_MODULE(CilBranch);

class CilNetworkImpl : public torch::nn::Module {
 public:
  /// Builds the network of @p config with torch's default initialisation (seed it with
  /// torch::manual_seed for a reproducible one).
  /// @throws std::invalid_argument if @p config is invalid (NetworkConfig::Validate).
  explicit CilNetworkImpl(const NetworkConfig& config);

  /// @p image [B, 3, 88, 200] float in [0, 1] (ImageTensor), @p speed [B, 1] float in units of
  /// speed_scale_mps (SpeedTensor). Dropout and batch norm follow train() / eval().
  /// (Lower case: torch's module holder calls forward.)
  /// @throws std::invalid_argument naming the shapes when they are not these.
  CilOutput forward(const torch::Tensor& image, const torch::Tensor& speed);

  /// forward, also returning convolution @p conv_number's (1..kConvCount, the state dict's
  /// conv1..conv8) activation after its ReLU, for Grad-CAM (svr/cil/grad_cam.h). The activation
  /// is detached from the layers below it and made a leaf that requires grad, so
  /// torch::autograd::grad(output, {activation}) gives d output / d activation whatever the
  /// parameters' requires_grad (no gradient reaches the layers below it). Call outside
  /// torch::NoGradGuard / InferenceMode. The outputs equal forward's.
  /// @throws std::invalid_argument as forward, and naming @p conv_number outside 1..kConvCount.
  CilActivationOutput forward_with_activation(const torch::Tensor& image, const torch::Tensor& speed, int conv_number);

  const NetworkConfig& config() const { return config_; }

 private:
  /// forward's body; when @p leaf_conv is 1..kConvCount, that convolution's activation is made
  /// a leaf that requires grad and written to @p activation, and the branches' outputs before
  /// their activations to @p raw_actions.
  CilOutput Run(const torch::Tensor& image, const torch::Tensor& speed, int leaf_conv, torch::Tensor* activation,
                torch::Tensor* raw_actions);

  NetworkConfig config_;
  LayerSizes sizes_;
  std::vector<torch::nn::Conv2d> convs_;
  std::vector<torch::nn::BatchNorm2d> norms_;
  torch::nn::Linear image_fc1_{nullptr};
  torch::nn::Linear image_fc2_{nullptr};
  torch::nn::Linear speed_fc1_{nullptr};
  torch::nn::Linear speed_fc2_{nullptr};
  torch::nn::Linear join_fc_{nullptr};
  std::vector<CilBranch> command_branches_;  ///< in branch order
  CilBranch speed_branch_{nullptr};
};
TORCH_MODULE(CilNetwork);

/// Each sample's branch of @p actions [B, kCommandCount, kActionCount]: [B, kActionCount],
/// row b = actions[b, branch_indices[b]]. @p branch_indices is [B] int64 (BranchIndexTensor).
/// @throws std::invalid_argument naming the shapes when they disagree.
torch::Tensor SelectBranch(const torch::Tensor& actions, const torch::Tensor& branch_indices);

/// [B] int64 of BranchIndex(commands[b]).
torch::Tensor BranchIndexTensor(const std::vector<Command>& commands);

/// [B, 3, 88, 200] float in [0, 1] from network inputs (CropAndResize's output).
/// @throws std::invalid_argument as ToChwUnitFloat for an image of another size or type.
torch::Tensor ImageTensor(const std::vector<cv::Mat>& network_inputs);

/// [B, 1] float: speeds_mps[b] / config.speed_scale_mps.
torch::Tensor SpeedTensor(const std::vector<double>& speeds_mps, const NetworkConfig& config);

/// Number of elements of all of @p network's parameters (not its buffers).
std::int64_t ParameterCount(CilNetwork& network);

/// @p network's parameters and buffers by state-dict name, in registration order:
/// parameters first, then buffers (batch-norm running statistics and counters).
std::vector<std::pair<std::string, torch::Tensor>> NamedTensors(CilNetwork& network);

}  // namespace svr::cil
