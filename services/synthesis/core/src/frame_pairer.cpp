#include "svr/synthesis/frame_pairer.h"

namespace svr::synthesis {

void PairingConfig::Validate() const {
  if (!std::isfinite(max_offset_s) || max_offset_s < 0) {
    throw std::invalid_argument("PairingConfig: max_offset_s must be finite and >= 0, got " +
                                std::to_string(max_offset_s));
  }
  if (max_pending < 1) {
    throw std::invalid_argument("PairingConfig: max_pending must be >= 1, got 0");
  }
}

}  // namespace svr::synthesis
