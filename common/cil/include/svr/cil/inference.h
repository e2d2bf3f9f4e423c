#pragma once

// A trained CIL network driving: camera image, measured speed and route command in, action
// out, on the caller's thread. No torch in this header, so the policy service's headers stay
// free of it; the implementation includes it.
//
// Decide = CropAndResize (svr/cil/input.h) -> the network in eval and inference mode (no autograd) ->
// the command's branch -> PostProcess (svr/cil/post_processing.h).

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "svr/cil/command.h"
#include "svr/cil/network_config.h"
#include "svr/cil/post_processing.h"

namespace svr::cil {

struct InferenceConfig {
  PostProcessConfig post_processing;
  /// Threads libtorch may use for one forward pass; applied process-wide
  /// (torch::set_num_threads) when the model is loaded. 1: the policy decides on one core
  /// and leaves the other to the rest of the loop. >= 1.
  int threads = 1;

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

/// What Decide returns.
struct Decision {
  Action action;                   ///< after post-processing: what to send
  Action network;                  ///< the command branch's output before it
  double predicted_speed_mps = 0;  ///< the speed branch's estimate from the image alone
};

/// Not thread-safe: one thread calls Decide.
class CilInference {
 public:
  /// Loads the model at @p model_path (svr/cil/model_io.h: the archive and its side file).
  /// @throws std::invalid_argument for an invalid @p config;
  /// @throws svr::ConfigError or ModelFileError as LoadModel.
  explicit CilInference(const std::string& model_path, const InferenceConfig& config = {});
  ~CilInference();
  CilInference(CilInference&&) noexcept;
  CilInference& operator=(CilInference&&) noexcept;
  CilInference(const CilInference&) = delete;
  CilInference& operator=(const CilInference&) = delete;

  /// The action for camera image @p rgb_camera (320 x 240 CV_8UC3, RGB), measured forward
  /// speed @p speed_mps and route command @p command.
  /// @throws std::invalid_argument as CropAndResize for an image of another size or type.
  Decision Decide(const cv::Mat& rgb_camera, double speed_mps, Command command);
  /// Decide on an image already cropped and resized (CropAndResize's 88 x 200 CV_8UC3 RGB), as
  /// a training dataset holds it. @throws std::invalid_argument as ToChwUnitFloat otherwise.
  Decision DecideOnNetworkInput(const cv::Mat& network_input, double speed_mps, Command command);

  /// The loaded network's configuration (from its side file).
  const NetworkConfig& network_config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::cil
