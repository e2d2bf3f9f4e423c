#pragma once

// Service-manager notifications (sd_notify(3)) for units with Type=notify and WatchdogSec=.
// Every function is a no-op returning false when the process was not started by systemd
// with a notification socket (NOTIFY_SOCKET unset), so programs call them unconditionally.

#include <chrono>
#include <optional>
#include <string>

namespace svr::systemd {

/// Tells the service manager that start-up is complete (READY=1), with @p status as the
/// STATUS= line `systemctl status` shows. Returns true if a notification was sent.
bool Ready(const std::string& status = "running");

/// Keeps the unit's watchdog from firing (WATCHDOG=1). Returns true if sent.
bool WatchdogPing();

/// Tells the service manager that an orderly shutdown has begun (STOPPING=1). Returns true if sent.
bool Stopping(const std::string& status = "stopping");

/// The unit's watchdog timeout (WATCHDOG_USEC, if WATCHDOG_PID is unset or names this
/// process); nullopt when no watchdog is armed. Ping at least every half of it.
std::optional<std::chrono::microseconds> WatchdogTimeout();

}  // namespace svr::systemd
