#pragma once

// The training loss: the paper's footnote (Experiment 3) on the branch each sample's command
// selects, plus CILRS's speed-prediction term, weighted as in coiltraine:
//
//   L = branch_weight * mean_b( lambda_s e(s_b, s*_b) + lambda_t e(t_b, t*_b) + lambda_b e(b_b, b*_b) )
//     + speed_weight  * mean_b( e(v_b, v*_b) )
//
// with e(x, y) = (x - y)^2 (L2, the footnote's ||.||_2^2 of a scalar) or |x - y| (L1), the
// actions of the selected branch only (the other three branches get no gradient from sample
// b), v the speed branch's prediction and v* the measured speed the sample was recorded at
// (both in units of NetworkConfig::speed_scale_mps). Includes torch.

#include <torch/torch.h>

#include "svr/cil/network.h"
#include "svr/cil/network_config.h"

namespace svr::cil {

/// The loss of one batch.
struct LossTerms {
  torch::Tensor total;  ///< scalar, differentiable: L above
  /// Batch means of e(.,.) before any weight, for progress output.
  double steer = 0;
  double throttle = 0;
  double brake = 0;
  double speed = 0;
};

/// L of @p output for samples whose commands select @p branch_indices ([B] int64,
/// BranchIndexTensor), expert actions @p target_actions ([B, kActionCount]: steer, throttle,
/// brake) and measured speeds @p target_speed ([B, 1], as the network's speed input).
/// @p config must be valid.
/// @throws std::invalid_argument naming the shapes when they disagree.
LossTerms ComputeLoss(const CilOutput& output, const torch::Tensor& branch_indices,
                      const torch::Tensor& target_actions, const torch::Tensor& target_speed,
                      const LossConfig& config);

}  // namespace svr::cil
