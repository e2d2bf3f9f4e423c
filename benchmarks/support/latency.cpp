#include "latency.h"

#include <algorithm>
#include <cstring>

namespace svr::bench {

std::int64_t HeaderStampNs(const std::vector<std::uint8_t>& cdr) {
  if (cdr.size() < 12) return -1;
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
  std::memcpy(&sec, cdr.data() + 4, 4);
  std::memcpy(&nanosec, cdr.data() + 8, 4);
  return static_cast<std::int64_t>(sec) * 1'000'000'000LL + nanosec;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const std::size_t index = std::min(values.size() - 1, static_cast<std::size_t>(p * (values.size() - 1) + 0.5));
  return values[index];
}

bool HeldStartClock::Tick(std::int64_t now_ns) {
  if (held_ns_ < 0) held_ns_ = now_ns;
  if (now_ns <= held_ns_) return false;
  if (first_ns_ < 0) first_ns_ = now_ns;
  last_ns_ = now_ns;
  return true;
}

double HeldStartClock::ElapsedS() const {
  return first_ns_ < 0 ? 0.0 : static_cast<double>(last_ns_ - first_ns_) * 1e-9;
}

}  // namespace svr::bench
