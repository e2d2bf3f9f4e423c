#pragma once

#include <stdexcept>

namespace svr::msgs {

/// Thrown by every svr::msgs conversion that rejects its input. The message names
/// the message type, the field and the offending value, e.g.
/// "PointCloud2: row_step 100 < width 10 * point_step 22".
class ConversionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace svr::msgs
