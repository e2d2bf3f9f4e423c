#include "svr/cil/loss.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace svr::cil {

namespace {

torch::Tensor Error(const torch::Tensor& prediction, const torch::Tensor& target, LossNorm norm) {
  const torch::Tensor difference = prediction - target;
  return norm == LossNorm::kL1 ? difference.abs() : difference.square();
}

std::string ShapeOf(const torch::Tensor& tensor) {
  std::ostringstream out;
  out << tensor.sizes();
  return out.str();
}

}  // namespace

LossTerms ComputeLoss(const CilOutput& output, const torch::Tensor& branch_indices,
                      const torch::Tensor& target_actions, const torch::Tensor& target_speed,
                      const LossConfig& config) {
  const std::int64_t batch = output.actions.size(0);
  if (target_actions.dim() != 2 || target_actions.size(0) != batch || target_actions.size(1) != kActionCount ||
      target_speed.dim() != 2 || target_speed.size(0) != batch || target_speed.size(1) != 1 ||
      output.speed.sizes() != target_speed.sizes()) {
    throw std::invalid_argument("ComputeLoss: for a batch of " + std::to_string(batch) + ", target actions " +
                                ShapeOf(target_actions) + ", target speed " + ShapeOf(target_speed) +
                                " and predicted speed " + ShapeOf(output.speed) + " must be [B, " +
                                std::to_string(kActionCount) + "], [B, 1] and [B, 1]");
  }
  const torch::Tensor selected = SelectBranch(output.actions, branch_indices);
  const torch::Tensor action_error = Error(selected, target_actions, config.norm).mean(0);  // [kActionCount]
  const torch::Tensor speed_error = Error(output.speed, target_speed, config.norm).mean();
  const torch::Tensor weighted_actions = config.steer_weight * action_error[kSteer] +
                                         config.throttle_weight * action_error[kThrottle] +
                                         config.brake_weight * action_error[kBrake];
  LossTerms terms;
  terms.total = config.branch_weight * weighted_actions + config.speed_weight * speed_error;
  const torch::Tensor components = action_error.detach();
  terms.steer = components[kSteer].item<double>();
  terms.throttle = components[kThrottle].item<double>();
  terms.brake = components[kBrake].item<double>();
  terms.speed = speed_error.detach().item<double>();
  return terms;
}

}  // namespace svr::cil
