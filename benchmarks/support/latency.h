// What the latency benchmarks (closed loop, two hosts) measure with: header stamps read from
// raw samples, percentiles, and sim time on /clock after the gateway's held start.
#pragma once

#include <cstdint>
#include <vector>

namespace svr::bench {

/// The header stamp (ns) of a serialized stamped message, -1 if @p cdr is too short: after the
/// 4-byte encapsulation, int32 sec and uint32 nanosec of std_msgs/Header (the first field of
/// every stamped ROS 2 message; /clock's first field is the time itself). Reading the bytes
/// keeps an observer cheap at camera and lidar rates.
std::int64_t HeaderStampNs(const std::vector<std::uint8_t>& cdr);

/// The @p p quantile (0-1, nearest rank) of @p values; 0 for none.
double Percentile(std::vector<double> values, double p);

/// Sim time from /clock ticks, measured from the first tick after the gateway's held start
/// (it repeats its start time until the policy's first command).
class HeldStartClock {
 public:
  /// @return true when @p now_ns is past the held start (the tick counts).
  bool Tick(std::int64_t now_ns);
  bool started() const { return first_ns_ >= 0; }
  /// Sim seconds from the first counted tick to the last; 0 before one.
  double ElapsedS() const;

 private:
  std::int64_t held_ns_ = -1;
  std::int64_t first_ns_ = -1;
  std::int64_t last_ns_ = -1;
};

}  // namespace svr::bench
