#include "svr/cil/inference.h"

#include <stdexcept>
#include <string>

#include "svr/cil/input.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"

namespace svr::cil {

void InferenceConfig::Validate() const {
  post_processing.Validate();
  if (threads < 1) throw std::invalid_argument("InferenceConfig: threads = " + std::to_string(threads) + " must be >= 1");
}

struct CilInference::Impl {
  InferenceConfig config;
  CilNetwork network{nullptr};
  NetworkConfig network_config;
  torch::Tensor image = torch::empty({1, kInputChannels, kInputHeight, kInputWidth}, torch::kFloat);
  torch::Tensor speed = torch::empty({1, 1}, torch::kFloat);
};

CilInference::CilInference(const std::string& model_path, const InferenceConfig& config) : impl_(std::make_unique<Impl>()) {
  config.Validate();
  impl_->config = config;
  torch::set_num_threads(config.threads);
  impl_->network = LoadModel(model_path);
  impl_->network_config = impl_->network->config();
}

CilInference::~CilInference() = default;
CilInference::CilInference(CilInference&&) noexcept = default;
CilInference& CilInference::operator=(CilInference&&) noexcept = default;

Decision CilInference::Decide(const cv::Mat& rgb_camera, double speed_mps, Command command) {
  return DecideOnNetworkInput(CropAndResize(rgb_camera), speed_mps, command);
}

Decision CilInference::DecideOnNetworkInput(const cv::Mat& network_input, double speed_mps, Command command) {
  ToChwUnitFloat(network_input, impl_->image.data_ptr<float>());
  impl_->speed.data_ptr<float>()[0] = static_cast<float>(speed_mps / impl_->network_config.speed_scale_mps);
  // Inference mode: no autograd records and no version counters, cheaper than NoGradGuard.
  const torch::InferenceMode inference_mode;
  const CilOutput output = impl_->network->forward(impl_->image, impl_->speed);
  const torch::Tensor branch = output.actions[0][BranchIndex(command)];
  const auto values = branch.accessor<float, 1>();
  Decision decision;
  decision.network = {values[kSteer], values[kThrottle], values[kBrake]};
  decision.action = PostProcess(decision.network, speed_mps, impl_->config.post_processing);
  decision.predicted_speed_mps = output.speed[0][0].item<double>() * impl_->network_config.speed_scale_mps;
  return decision;
}

const NetworkConfig& CilInference::network_config() const { return impl_->network_config; }

}  // namespace svr::cil
