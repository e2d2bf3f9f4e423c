#include "svr/cil/network.h"

#include <sstream>
#include <stdexcept>
#include <string>

#include "svr/cil/input.h"

namespace svr::cil {

namespace {

std::string ShapeOf(const torch::Tensor& tensor) {
  std::ostringstream out;
  out << tensor.sizes();
  return out.str();
}

/// Dropout only where the rate is not 0, so a rate of 0 costs nothing and draws no random
/// numbers (the training run stays reproducible whatever the rates).
torch::Tensor Dropout(const torch::Tensor& x, double rate, bool training) {
  return rate > 0.0 ? torch::dropout(x, rate, training) : x;
}

const char* BranchName(Command command) {
  switch (command) {
    case Command::kFollowLane:
      return "branch_follow_lane";
    case Command::kLeft:
      return "branch_left";
    case Command::kRight:
      return "branch_right";
    case Command::kStraight:
      return "branch_straight";
  }
  return "branch_unknown";
}

}  // namespace

CilBranchImpl::CilBranchImpl(int inputs, int hidden, int outputs, double fc1_dropout, double fc2_dropout)
    : fc1_(register_module("fc1", torch::nn::Linear(inputs, hidden))),
      fc2_(register_module("fc2", torch::nn::Linear(hidden, hidden))),
      out_(register_module("out", torch::nn::Linear(hidden, outputs))),
      fc1_dropout_(fc1_dropout),
      fc2_dropout_(fc2_dropout) {}

torch::Tensor CilBranchImpl::forward(const torch::Tensor& features) {
  torch::Tensor x = torch::relu(Dropout(fc1_->forward(features), fc1_dropout_, is_training()));
  x = torch::relu(Dropout(fc2_->forward(x), fc2_dropout_, is_training()));
  return out_->forward(x);
}

CilNetworkImpl::CilNetworkImpl(const NetworkConfig& config) : config_(config) {
  config_.Validate();
  sizes_ = LayerSizesOf(config_);
  int channels = kInputChannels;
  for (int i = 0; i < kConvCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int out = sizes_.conv_channels[k];
    const std::string number = std::to_string(i + 1);
    convs_.push_back(register_module(
        "conv" + number,
        torch::nn::Conv2d(torch::nn::Conv2dOptions(channels, out, kConvKernels[k]).stride(kConvStrides[k]))));
    norms_.push_back(register_module("bn" + number, torch::nn::BatchNorm2d(out)));
    channels = out;
  }
  image_fc1_ = register_module("image_fc1", torch::nn::Linear(sizes_.flattened, sizes_.image_fc));
  image_fc2_ = register_module("image_fc2", torch::nn::Linear(sizes_.image_fc, sizes_.image_fc));
  speed_fc1_ = register_module("speed_fc1", torch::nn::Linear(1, sizes_.speed_fc));
  speed_fc2_ = register_module("speed_fc2", torch::nn::Linear(sizes_.speed_fc, sizes_.speed_fc));
  join_fc_ = register_module("join_fc", torch::nn::Linear(sizes_.image_fc + sizes_.speed_fc, sizes_.join_fc));
  for (const Command command : kCommands) {
    command_branches_.push_back(register_module(
        BranchName(command), CilBranch(sizes_.join_fc, sizes_.branch_fc, kActionCount, config_.branch_fc1_dropout,
                                       config_.branch_fc2_dropout)));
  }
  speed_branch_ = register_module("branch_speed", CilBranch(sizes_.image_fc, sizes_.branch_fc, 1,
                                                            config_.branch_fc1_dropout, config_.branch_fc2_dropout));
}

CilOutput CilNetworkImpl::forward(const torch::Tensor& image, const torch::Tensor& speed) {
  return Run(image, speed, 0, nullptr, nullptr);
}

CilActivationOutput CilNetworkImpl::forward_with_activation(const torch::Tensor& image, const torch::Tensor& speed,
                                                            int conv_number) {
  if (conv_number < 1 || conv_number > kConvCount) {
    throw std::invalid_argument("CilNetwork: convolution " + std::to_string(conv_number) + " does not exist, expected 1.." +
                                std::to_string(kConvCount));
  }
  CilActivationOutput result;
  result.output = Run(image, speed, conv_number, &result.activation, &result.raw_actions);
  return result;
}

CilOutput CilNetworkImpl::Run(const torch::Tensor& image, const torch::Tensor& speed, int leaf_conv,
                              torch::Tensor* activation, torch::Tensor* raw_actions) {
  if (image.dim() != 4 || image.size(1) != kInputChannels || image.size(2) != kInputHeight ||
      image.size(3) != kInputWidth) {
    throw std::invalid_argument("CilNetwork: image batch has shape " + ShapeOf(image) + ", expected [B, " +
                                std::to_string(kInputChannels) + ", " + std::to_string(kInputHeight) + ", " +
                                std::to_string(kInputWidth) + "]");
  }
  if (speed.dim() != 2 || speed.size(0) != image.size(0) || speed.size(1) != 1) {
    throw std::invalid_argument("CilNetwork: speed batch has shape " + ShapeOf(speed) + ", expected [" +
                                std::to_string(image.size(0)) + ", 1] for an image batch of " +
                                std::to_string(image.size(0)));
  }
  const bool training = is_training();
  torch::Tensor x = image;
  for (std::size_t i = 0; i < convs_.size(); ++i) {
    x = torch::relu(Dropout(norms_[i]->forward(convs_[i]->forward(x)), config_.conv_dropout, training));
    if (static_cast<int>(i) + 1 == leaf_conv) {
      x = x.detach().requires_grad_(true);
      *activation = x;
    }
  }
  x = x.flatten(1);
  x = torch::relu(Dropout(image_fc1_->forward(x), config_.image_fc_dropout, training));
  const torch::Tensor image_features = torch::relu(Dropout(image_fc2_->forward(x), config_.image_fc_dropout, training));
  torch::Tensor v = torch::relu(Dropout(speed_fc1_->forward(speed), config_.speed_fc_dropout, training));
  v = torch::relu(Dropout(speed_fc2_->forward(v), config_.speed_fc_dropout, training));
  const torch::Tensor joined = torch::relu(
      Dropout(join_fc_->forward(torch::cat({image_features, v}, 1)), config_.join_fc_dropout, training));

  std::vector<torch::Tensor> branches;
  std::vector<torch::Tensor> raw_branches;
  branches.reserve(command_branches_.size());
  for (CilBranch& branch : command_branches_) {
    const torch::Tensor raw = branch->forward(joined);
    if (raw_actions != nullptr) raw_branches.push_back(raw);
    branches.push_back(torch::cat({torch::tanh(raw.narrow(1, kSteer, 1)),
                                   torch::sigmoid(raw.narrow(1, kThrottle, kActionCount - kThrottle))},
                                  1));
  }
  CilOutput output;
  output.actions = torch::stack(branches, 1);
  if (raw_actions != nullptr) *raw_actions = torch::stack(raw_branches, 1);
  output.speed = speed_branch_->forward(image_features);
  return output;
}

torch::Tensor SelectBranch(const torch::Tensor& actions, const torch::Tensor& branch_indices) {
  if (actions.dim() != 3 || actions.size(1) != kCommandCount || actions.size(2) != kActionCount ||
      branch_indices.dim() != 1 || branch_indices.size(0) != actions.size(0)) {
    throw std::invalid_argument("SelectBranch: actions " + ShapeOf(actions) + " and branch indices " +
                                ShapeOf(branch_indices) + " are not [B, " + std::to_string(kCommandCount) +
                                ", " + std::to_string(kActionCount) + "] and [B]");
  }
  const torch::Tensor index = branch_indices.to(torch::kLong).view({-1, 1, 1}).expand({-1, 1, kActionCount});
  return actions.gather(1, index).squeeze(1);
}

torch::Tensor BranchIndexTensor(const std::vector<Command>& commands) {
  torch::Tensor indices = torch::empty({static_cast<std::int64_t>(commands.size())}, torch::kLong);
  auto accessor = indices.accessor<std::int64_t, 1>();
  for (std::size_t b = 0; b < commands.size(); ++b) accessor[static_cast<std::int64_t>(b)] = BranchIndex(commands[b]);
  return indices;
}

torch::Tensor ImageTensor(const std::vector<cv::Mat>& network_inputs) {
  torch::Tensor batch = torch::empty(
      {static_cast<std::int64_t>(network_inputs.size()), kInputChannels, kInputHeight, kInputWidth}, torch::kFloat);
  float* data = batch.data_ptr<float>();
  for (std::size_t b = 0; b < network_inputs.size(); ++b) {
    ToChwUnitFloat(network_inputs[b], data + b * kInputFloatCount);
  }
  return batch;
}

torch::Tensor SpeedTensor(const std::vector<double>& speeds_mps, const NetworkConfig& config) {
  torch::Tensor batch = torch::empty({static_cast<std::int64_t>(speeds_mps.size()), 1}, torch::kFloat);
  auto accessor = batch.accessor<float, 2>();
  for (std::size_t b = 0; b < speeds_mps.size(); ++b) {
    accessor[static_cast<std::int64_t>(b)][0] = static_cast<float>(speeds_mps[b] / config.speed_scale_mps);
  }
  return batch;
}

std::int64_t ParameterCount(CilNetwork& network) {
  std::int64_t count = 0;
  for (const torch::Tensor& parameter : network->parameters()) count += parameter.numel();
  return count;
}

std::vector<std::pair<std::string, torch::Tensor>> NamedTensors(CilNetwork& network) {
  std::vector<std::pair<std::string, torch::Tensor>> tensors;
  for (const auto& item : network->named_parameters()) tensors.emplace_back(item.key(), item.value());
  for (const auto& item : network->named_buffers()) tensors.emplace_back(item.key(), item.value());
  return tensors;
}

}  // namespace svr::cil
