#include "svr/msgs/time.h"
#include "svr/msgs/header.h"

#include <limits>
#include <string>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

void CheckNanosec(const char* type, std::uint32_t nanosec) {
  if (nanosec >= kNanosecondsPerSecond) {
    throw ConversionError(std::string(type) + ": nanosec " + std::to_string(nanosec) +
                          " >= 1000000000");
  }
}

}  // namespace

std::int64_t ToNanoseconds(const builtin_interfaces::msg::Time& time) {
  if (time.sec() < 0) {
    throw ConversionError("Time: sec " + std::to_string(time.sec()) + " is negative");
  }
  CheckNanosec("Time", time.nanosec());
  return time.sec() * kNanosecondsPerSecond + time.nanosec();
}

builtin_interfaces::msg::Time ToTimeMsg(std::int64_t ns) {
  if (ns < 0) {
    throw ConversionError("Time: " + std::to_string(ns) + " ns is negative");
  }
  const std::int64_t sec = ns / kNanosecondsPerSecond;
  if (sec > std::numeric_limits<std::int32_t>::max()) {
    throw ConversionError("Time: " + std::to_string(ns) + " ns has sec " + std::to_string(sec) +
                          " > INT32_MAX");
  }
  builtin_interfaces::msg::Time time;
  time.sec(static_cast<std::int32_t>(sec));
  time.nanosec(static_cast<std::uint32_t>(ns - sec * kNanosecondsPerSecond));
  return time;
}

std::int64_t ToNanoseconds(const builtin_interfaces::msg::Duration& duration) {
  CheckNanosec("Duration", duration.nanosec());
  return duration.sec() * kNanosecondsPerSecond + duration.nanosec();
}

builtin_interfaces::msg::Duration ToDurationMsg(std::int64_t ns) {
  // Floor division, so that nanosec stays a non-negative fraction of a second.
  std::int64_t sec = ns / kNanosecondsPerSecond;
  if (ns % kNanosecondsPerSecond < 0) --sec;
  if (sec < std::numeric_limits<std::int32_t>::min() ||
      sec > std::numeric_limits<std::int32_t>::max()) {
    throw ConversionError("Duration: " + std::to_string(ns) + " ns has sec " +
                          std::to_string(sec) + " outside int32");
  }
  builtin_interfaces::msg::Duration duration;
  duration.sec(static_cast<std::int32_t>(sec));
  duration.nanosec(static_cast<std::uint32_t>(ns - sec * kNanosecondsPerSecond));
  return duration;
}

std_msgs::msg::Header MakeHeader(std::int64_t stamp_ns, const std::string& frame_id) {
  std_msgs::msg::Header header;
  header.stamp(ToTimeMsg(stamp_ns));
  header.frame_id(frame_id);
  return header;
}

}  // namespace svr::msgs
