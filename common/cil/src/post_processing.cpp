#include "svr/cil/post_processing.h"

#include <stdexcept>
#include <string>

namespace svr::cil {

void PostProcessConfig::Validate() const {
  if (!(brake_threshold >= 0.0 && brake_threshold <= 1.0)) {
    throw std::invalid_argument("PostProcessConfig: brake_threshold = " + std::to_string(brake_threshold) +
                                " is not in [0, 1]");
  }
  if (!(speed_limit_mps > 0.0)) {
    throw std::invalid_argument("PostProcessConfig: speed_limit_mps = " + std::to_string(speed_limit_mps) +
                                " must be > 0");
  }
}

Action PostProcess(const Action& network, double speed_mps, const PostProcessConfig& config) {
  Action action = network;
  if (action.brake < config.brake_threshold) action.brake = 0.0;
  if (action.throttle > action.brake) action.brake = 0.0;
  if (speed_mps > config.speed_limit_mps) action.throttle = 0.0;
  return action;
}

}  // namespace svr::cil
