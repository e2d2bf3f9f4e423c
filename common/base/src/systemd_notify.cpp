#include "svr/base/systemd_notify.h"

#include <systemd/sd-daemon.h>

namespace svr::systemd {

namespace {

// sd_notify() returns > 0 when sent, 0 when there is no socket, < 0 on an error. An error is
// not fatal for a service (it still runs; systemd will time it out and say so).
bool Notify(const std::string& state) { return ::sd_notify(0, state.c_str()) > 0; }

}  // namespace

bool Ready(const std::string& status) { return Notify("READY=1\nSTATUS=" + status); }

bool WatchdogPing() { return Notify("WATCHDOG=1"); }

bool Stopping(const std::string& status) { return Notify("STOPPING=1\nSTATUS=" + status); }

std::optional<std::chrono::microseconds> WatchdogTimeout() {
  std::uint64_t usec = 0;
  if (::sd_watchdog_enabled(0, &usec) <= 0 || usec == 0) return std::nullopt;
  return std::chrono::microseconds(usec);
}

}  // namespace svr::systemd
