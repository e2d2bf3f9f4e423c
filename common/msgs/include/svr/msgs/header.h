#pragma once

#include <cstdint>
#include <string>

#include "std_msgs/msg/Header.h"

namespace svr::msgs {

/// A std_msgs/Header with @p stamp_ns (ns since the epoch of the node's clock) and @p frame_id.
/// @throws ConversionError as ToTimeMsg for a stamp outside the message's range.
std_msgs::msg::Header MakeHeader(std::int64_t stamp_ns, const std::string& frame_id);

}  // namespace svr::msgs
