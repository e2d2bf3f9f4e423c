#pragma once

// Configuration of the CIL network and of its training loss: plain structs with CIL's values
// as defaults (carla-simulator/imitation-learning's network and dropout vector, coiltraine's
// loss weights), each with one loader from YAML (svr::ConfigNode, strict) and a Validate().
// No torch here: the trainer and the policy service read these without it.
//
// YAML (every key optional; the caller rejects unknown keys on its root):
//
//   network:
//     width_multiplier: 1.0    # channels and FC widths x this (1 = CIL, 0.25 = reduced)
//     conv_dropout: 0.0        # after each convolution's batch norm
//     image_fc_dropout: 0.3    # after each of the two image FCs
//     speed_fc_dropout: 0.5    # after each of the two measured-speed FCs
//     join_fc_dropout: 0.5     # after the FC on the joined features
//     branch_fc1_dropout: 0.5  # after the first FC of every branch
//     branch_fc2_dropout: 0.0  # after the second FC of every branch
//     speed_scale_mps: 1.0     # measured and predicted speed are in units of this
//   loss:
//     norm: l2                 # l2 (the paper's footnote) | l1
//     steer_weight: 0.5
//     throttle_weight: 0.45
//     brake_weight: 0.05
//     branch_weight: 0.95      # the selected command branch's weighted action error
//     speed_weight: 0.05       # the speed-prediction branch's error

#include <array>
#include <cstdint>

#include "svr/base/config.h"

namespace svr::cil {

/// The CIL network's shape parameters and dropout rates (svr/cil/network.h builds it).
struct NetworkConfig {
  /// Multiplies every convolution's channel count and every FC's width (rounded to the nearest
  /// integer, at least 1). 1 is CIL's network; 0.25 the reduced one that trains in minutes on
  /// a CPU. [1/512, 4].
  double width_multiplier = 1.0;
  /// Dropout probabilities, each in [0, 1). CIL's dropout vector keeps 1.0 of the conv
  /// activations, 0.7 of the image FCs', 0.5 of the speed FCs', the join FC's and the first
  /// branch FC's, and 1.0 of the second branch FC's.
  double conv_dropout = 0.0;
  double image_fc_dropout = 0.3;
  double speed_fc_dropout = 0.5;
  double join_fc_dropout = 0.5;
  double branch_fc1_dropout = 0.5;
  double branch_fc2_dropout = 0.0;
  /// m/s; the measured speed enters the network divided by this and the predicted speed
  /// leaves in the same unit. 1 m/s is the LIMO's top speed (svr::vehicle::BicycleParams), so
  /// the speed input lies in [0, 1] like the image's. > 0, <= 100.
  double speed_scale_mps = 1.0;

  /// Reads @p node's keys (see the file comment); absent keys keep the defaults above. Does
  /// not reject unknown keys: the caller does that on its root.
  /// @throws svr::ConfigError naming file, key and line for a value of the wrong type or out
  ///   of range.
  static NetworkConfig FromConfig(const ConfigNode& node);

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

/// Which norm the loss takes of each action error.
enum class LossNorm : std::uint8_t {
  kL2 = 0,  ///< squared error (the paper's footnote, CIL)
  kL1 = 1,  ///< absolute error
};

/// "l2", "l1".
const char* ToString(LossNorm norm);

/// Weights of the training loss (svr/cil/loss.h has the formula).
struct LossConfig {
  LossNorm norm = LossNorm::kL2;
  double steer_weight = 0.5;     ///< lambda_s, >= 0
  double throttle_weight = 0.45; ///< lambda_t, >= 0
  double brake_weight = 0.05;    ///< lambda_b, >= 0
  double branch_weight = 0.95;   ///< the selected branch's term, >= 0
  double speed_weight = 0.05;    ///< the speed branch's term, >= 0

  /// Reads @p node's keys (see the file comment); absent keys keep the defaults above.
  /// @throws svr::ConfigError naming file, key and line for a value of the wrong type, out of
  ///   range, an unknown norm, or weights Validate() refuses.
  static LossConfig FromConfig(const ConfigNode& node);

  /// @throws std::invalid_argument when a weight is negative or not finite, when all three
  ///   action weights are 0, or when branch_weight and speed_weight are both 0 (nothing to learn).
  void Validate() const;
};

/// Number of convolutions of the CIL network.
inline constexpr int kConvCount = 8;
/// CIL's full-width channel counts, kernel sizes and strides; no padding ("VALID").
inline constexpr std::array<int, kConvCount> kFullConvChannels = {32, 32, 64, 64, 128, 128, 256, 256};
inline constexpr std::array<int, kConvCount> kConvKernels = {5, 3, 3, 3, 3, 3, 3, 3};
inline constexpr std::array<int, kConvCount> kConvStrides = {2, 1, 2, 1, 2, 1, 1, 1};
/// CIL's full-width FC sizes.
inline constexpr int kFullImageFc = 512;   ///< two FCs on the flattened conv features
inline constexpr int kFullSpeedFc = 128;   ///< two FCs on the measured speed
inline constexpr int kFullJoinFc = 512;    ///< one FC on image + speed features
inline constexpr int kFullBranchFc = 256;  ///< two FCs per branch before its output layer
/// Outputs of a command branch: steer, throttle, brake (in this order everywhere).
inline constexpr int kActionCount = 3;
inline constexpr int kSteer = 0;
inline constexpr int kThrottle = 1;
inline constexpr int kBrake = 2;

/// The layer widths of a network of @p config's width multiplier, and the conv stack's
/// output size on the 88 x 200 input.
struct LayerSizes {
  std::array<int, kConvCount> conv_channels{};
  int image_fc = 0;
  int speed_fc = 0;
  int join_fc = 0;
  int branch_fc = 0;
  int conv_out_height = 0;  ///< rows after the last convolution (2 for 88 input rows)
  int conv_out_width = 0;   ///< columns after it (16 for 200 input columns)
  /// Inputs of the first image FC: conv_channels.back() x conv_out_height x conv_out_width.
  int flattened = 0;
};

/// @p full x width_multiplier, rounded to the nearest integer, at least 1.
int ScaledWidth(int full, double width_multiplier);

/// The sizes of @p config's network (config must be valid).
LayerSizes LayerSizesOf(const NetworkConfig& config);

/// Number of trainable parameters of @p config's network (weights and biases of every layer,
/// batch-norm scales and shifts; not the batch-norm running statistics).
std::int64_t ParameterCount(const NetworkConfig& config);

}  // namespace svr::cil
