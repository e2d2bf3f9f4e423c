// What docs/benchmarks.md says about the machine and the moment of a run.
#pragma once

#include <string>

namespace svr::bench {

/// The current time as "2026-12-19 23:58 UTC".
std::string UtcMinuteNow();

/// The CPU's model name from /proc/cpuinfo; "unknown" where it has none.
std::string CpuModel();

/// The 1-minute load average as /proc/loadavg prints it; "unknown" if unreadable.
std::string LoadAverage1Min();

}  // namespace svr::bench
