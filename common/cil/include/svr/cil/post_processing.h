#pragma once

// CIL's post-processing of the network's action at inference (carla-simulator/imitation-
// learning's agent), applied in this order:
//   1. brake < brake_threshold (0.1)  -> brake = 0     (the brake output is noisy near 0)
//   2. throttle > brake               -> brake = 0     (never press both)
//   3. speed > speed_limit_mps        -> throttle = 0  (the network has no hard speed limit)
// Steer passes through. No torch here.

namespace svr::cil {

/// One action: steer in [-1, 1] (positive left, as svr_msgs DriveCommand), throttle and brake
/// in [0, 1].
struct Action {
  double steer = 0;
  double throttle = 0;
  double brake = 0;
};

struct PostProcessConfig {
  double brake_threshold = 0.1;  ///< CIL's; brake outputs below it become 0. [0, 1]
  /// m/s; above it throttle becomes 0. CIL limits its car this way; the policy service passes
  /// the scenario's target speed. The default is the LIMO's top speed. > 0.
  double speed_limit_mps = 1.0;

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

/// @p network's action after the three rules of the file comment, at measured speed
/// @p speed_mps. @p config must be valid.
Action PostProcess(const Action& network, double speed_mps, const PostProcessConfig& config);

}  // namespace svr::cil
