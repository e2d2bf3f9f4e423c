#pragma once

#include <cstdint>

#include "builtin_interfaces/msg/Duration.h"
#include "builtin_interfaces/msg/Time.h"

namespace svr::msgs {

/// Nanoseconds since the epoch of `time`.
/// @throws ConversionError if time.sec < 0 or time.nanosec >= 1e9.
std::int64_t ToNanoseconds(const builtin_interfaces::msg::Time& time);

/// The Time message for `ns` nanoseconds since the epoch (nanosec in [0, 1e9)).
/// @throws ConversionError if ns < 0 or its seconds exceed INT32_MAX (year 2038).
builtin_interfaces::msg::Time ToTimeMsg(std::int64_t ns);

/// Signed nanoseconds of `duration`, ROS semantics: sec * 1e9 + nanosec, where sec
/// may be negative and nanosec is a non-negative fraction (-0.5 s is {-1, 5e8}).
/// @throws ConversionError if duration.nanosec >= 1e9.
std::int64_t ToNanoseconds(const builtin_interfaces::msg::Duration& duration);

/// The Duration message for signed `ns`: sec = floor(ns / 1e9), nanosec in [0, 1e9).
/// @throws ConversionError if sec does not fit in int32.
builtin_interfaces::msg::Duration ToDurationMsg(std::int64_t ns);

}  // namespace svr::msgs
