#include "svr/cil/network_config.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "svr/cil/command.h"
#include "svr/cil/input.h"

namespace svr::cil {

namespace {

/// At 1/512 the widest layer (512) is 1 wide: a smaller multiplier gives the same network.
constexpr double kMinWidthMultiplier = 1.0 / 512.0;
constexpr double kMaxWidthMultiplier = 4.0;
/// The YAML range of speed_scale_mps: (0, 100] m/s written as [1 mm/s, 100 m/s].
constexpr double kMinSpeedScaleMps = 0.001;
constexpr double kMaxSpeedScaleMps = 100.0;
/// Dropout of 1 would zero every activation; the YAML range stops just below it.
constexpr double kMaxDropout = 0.999;
constexpr double kMaxLossWeight = 1000.0;

void RequireDropout(double rate, const char* field) {
  if (!(rate >= 0.0 && rate < 1.0)) {
    throw std::invalid_argument(std::string("NetworkConfig: ") + field + " = " + std::to_string(rate) +
                                " is not a dropout probability in [0, 1)");
  }
}

void RequireWeight(double weight, const char* field) {
  if (!(std::isfinite(weight) && weight >= 0.0)) {
    throw std::invalid_argument(std::string("LossConfig: ") + field + " = " + std::to_string(weight) +
                                " must be finite and >= 0");
  }
}

/// Output size of a convolution without padding.
int ValidConvOutput(int input, int kernel, int stride) { return (input - kernel) / stride + 1; }

std::int64_t LinearParameters(std::int64_t inputs, std::int64_t outputs) { return inputs * outputs + outputs; }

}  // namespace

NetworkConfig NetworkConfig::FromConfig(const ConfigNode& node) {
  NetworkConfig c;
  c.width_multiplier = node.GetInRange<double>("width_multiplier", kMinWidthMultiplier, kMaxWidthMultiplier, c.width_multiplier);
  c.conv_dropout = node.GetInRange<double>("conv_dropout", 0.0, kMaxDropout, c.conv_dropout);
  c.image_fc_dropout = node.GetInRange<double>("image_fc_dropout", 0.0, kMaxDropout, c.image_fc_dropout);
  c.speed_fc_dropout = node.GetInRange<double>("speed_fc_dropout", 0.0, kMaxDropout, c.speed_fc_dropout);
  c.join_fc_dropout = node.GetInRange<double>("join_fc_dropout", 0.0, kMaxDropout, c.join_fc_dropout);
  c.branch_fc1_dropout = node.GetInRange<double>("branch_fc1_dropout", 0.0, kMaxDropout, c.branch_fc1_dropout);
  c.branch_fc2_dropout = node.GetInRange<double>("branch_fc2_dropout", 0.0, kMaxDropout, c.branch_fc2_dropout);
  c.speed_scale_mps = node.GetInRange<double>("speed_scale_mps", kMinSpeedScaleMps, kMaxSpeedScaleMps, c.speed_scale_mps);
  try {
    c.Validate();
  } catch (const std::invalid_argument& error) {
    throw node.Error("", error.what());
  }
  return c;
}

void NetworkConfig::Validate() const {
  if (!(width_multiplier >= kMinWidthMultiplier && width_multiplier <= kMaxWidthMultiplier)) {
    throw std::invalid_argument("NetworkConfig: width_multiplier = " + std::to_string(width_multiplier) +
                                " is not in [1/512, " + std::to_string(kMaxWidthMultiplier) + "]");
  }
  RequireDropout(conv_dropout, "conv_dropout");
  RequireDropout(image_fc_dropout, "image_fc_dropout");
  RequireDropout(speed_fc_dropout, "speed_fc_dropout");
  RequireDropout(join_fc_dropout, "join_fc_dropout");
  RequireDropout(branch_fc1_dropout, "branch_fc1_dropout");
  RequireDropout(branch_fc2_dropout, "branch_fc2_dropout");
  if (!(speed_scale_mps > 0.0 && speed_scale_mps <= kMaxSpeedScaleMps)) {
    throw std::invalid_argument("NetworkConfig: speed_scale_mps = " + std::to_string(speed_scale_mps) +
                                " is not in (0, " + std::to_string(kMaxSpeedScaleMps) + "] m/s");
  }
}

const char* ToString(LossNorm norm) { return norm == LossNorm::kL1 ? "l1" : "l2"; }

LossConfig LossConfig::FromConfig(const ConfigNode& node) {
  LossConfig c;
  const std::string norm = node.Get("norm", ToString(c.norm));
  if (norm == "l2") {
    c.norm = LossNorm::kL2;
  } else if (norm == "l1") {
    c.norm = LossNorm::kL1;
  } else {
    throw node.Error("norm", "'" + norm + "' is not a loss norm: use l2 or l1");
  }
  c.steer_weight = node.GetInRange<double>("steer_weight", 0.0, kMaxLossWeight, c.steer_weight);
  c.throttle_weight = node.GetInRange<double>("throttle_weight", 0.0, kMaxLossWeight, c.throttle_weight);
  c.brake_weight = node.GetInRange<double>("brake_weight", 0.0, kMaxLossWeight, c.brake_weight);
  c.branch_weight = node.GetInRange<double>("branch_weight", 0.0, kMaxLossWeight, c.branch_weight);
  c.speed_weight = node.GetInRange<double>("speed_weight", 0.0, kMaxLossWeight, c.speed_weight);
  try {
    c.Validate();
  } catch (const std::invalid_argument& error) {
    throw node.Error("", error.what());
  }
  return c;
}

void LossConfig::Validate() const {
  RequireWeight(steer_weight, "steer_weight");
  RequireWeight(throttle_weight, "throttle_weight");
  RequireWeight(brake_weight, "brake_weight");
  RequireWeight(branch_weight, "branch_weight");
  RequireWeight(speed_weight, "speed_weight");
  if (steer_weight == 0.0 && throttle_weight == 0.0 && brake_weight == 0.0) {
    throw std::invalid_argument("LossConfig: steer_weight, throttle_weight and brake_weight are all 0");
  }
  if (branch_weight == 0.0 && speed_weight == 0.0) {
    throw std::invalid_argument("LossConfig: branch_weight and speed_weight are both 0");
  }
}

int ScaledWidth(int full, double width_multiplier) {
  return std::max(1, static_cast<int>(std::lround(static_cast<double>(full) * width_multiplier)));
}

LayerSizes LayerSizesOf(const NetworkConfig& config) {
  LayerSizes sizes;
  int height = kInputHeight;
  int width = kInputWidth;
  for (int i = 0; i < kConvCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    sizes.conv_channels[k] = ScaledWidth(kFullConvChannels[k], config.width_multiplier);
    height = ValidConvOutput(height, kConvKernels[k], kConvStrides[k]);
    width = ValidConvOutput(width, kConvKernels[k], kConvStrides[k]);
  }
  sizes.conv_out_height = height;
  sizes.conv_out_width = width;
  sizes.flattened = sizes.conv_channels.back() * height * width;
  sizes.image_fc = ScaledWidth(kFullImageFc, config.width_multiplier);
  sizes.speed_fc = ScaledWidth(kFullSpeedFc, config.width_multiplier);
  sizes.join_fc = ScaledWidth(kFullJoinFc, config.width_multiplier);
  sizes.branch_fc = ScaledWidth(kFullBranchFc, config.width_multiplier);
  return sizes;
}

std::int64_t ParameterCount(const NetworkConfig& config) {
  const LayerSizes s = LayerSizesOf(config);
  std::int64_t count = 0;
  std::int64_t channels = kInputChannels;
  for (int i = 0; i < kConvCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::int64_t out = s.conv_channels[k];
    const std::int64_t kernel = kConvKernels[k];
    count += channels * out * kernel * kernel + out;  // convolution
    count += 2 * out;                                 // batch norm scale and shift
    channels = out;
  }
  count += LinearParameters(s.flattened, s.image_fc) + LinearParameters(s.image_fc, s.image_fc);
  count += LinearParameters(1, s.speed_fc) + LinearParameters(s.speed_fc, s.speed_fc);
  count += LinearParameters(s.image_fc + s.speed_fc, s.join_fc);
  const std::int64_t command_branch = LinearParameters(s.join_fc, s.branch_fc) +
                                      LinearParameters(s.branch_fc, s.branch_fc) +
                                      LinearParameters(s.branch_fc, kActionCount);
  count += kCommandCount * command_branch;
  count += LinearParameters(s.image_fc, s.branch_fc) + LinearParameters(s.branch_fc, s.branch_fc) +
           LinearParameters(s.branch_fc, 1);
  return count;
}

}  // namespace svr::cil
