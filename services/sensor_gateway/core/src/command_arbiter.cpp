#include "svr/gateway/command_arbiter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace svr::gateway {
namespace {

std::size_t Index(DriveSource source) { return static_cast<std::size_t>(source); }

bool IsKnownSource(DriveSource source) {
  return source == DriveSource::kHuman || source == DriveSource::kExpert || source == DriveSource::kPolicy;
}

/// The automatic source a mode selects; kUnknown for kManual (no automatic source).
DriveSource AutomaticSource(DriveMode mode) {
  switch (mode) {
    case DriveMode::kAutoExpert: return DriveSource::kExpert;
    case DriveMode::kAutoPolicy: return DriveSource::kPolicy;
    case DriveMode::kManual: break;
  }
  return DriveSource::kUnknown;
}

std::string Seconds(Nanoseconds ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f s", NsToSeconds(ns));
  return text;
}

}  // namespace

const char* ToString(DriveSource source) {
  switch (source) {
    case DriveSource::kUnknown: return "unknown";
    case DriveSource::kHuman: return "human";
    case DriveSource::kExpert: return "expert";
    case DriveSource::kPolicy: return "policy";
    case DriveSource::kSafety: return "safety";
  }
  return "invalid";
}

const char* ToString(DriveMode mode) {
  switch (mode) {
    case DriveMode::kManual: return "manual";
    case DriveMode::kAutoExpert: return "auto_expert";
    case DriveMode::kAutoPolicy: return "auto_policy";
  }
  return "invalid";
}

const char* ToString(ArbiterState state) {
  switch (state) {
    case ArbiterState::kDriving: return "driving";
    case ArbiterState::kWatchdogStop: return "watchdog_stop";
    case ArbiterState::kEstop: return "estop";
    case ArbiterState::kNoCommand: return "no_command";
  }
  return "invalid";
}

const char* ToString(SubmitResult result) {
  switch (result) {
    case SubmitResult::kAccepted: return "accepted";
    case SubmitResult::kNonFinite: return "non_finite";
    case SubmitResult::kOutOfRange: return "out_of_range";
    case SubmitResult::kSourceNotAllowed: return "source_not_allowed";
    case SubmitResult::kFutureStamp: return "future_stamp";
    case SubmitResult::kStale: return "stale";
    case SubmitResult::kStampNotIncreasing: return "stamp_not_increasing";
  }
  return "invalid";
}

DriveMode ParseDriveMode(const std::string& text) {
  for (DriveMode mode : {DriveMode::kManual, DriveMode::kAutoExpert, DriveMode::kAutoPolicy}) {
    if (text == ToString(mode)) return mode;
  }
  throw std::invalid_argument("unknown drive mode '" + text + "' (expected manual, auto_expert or auto_policy)");
}

void CommandArbiterConfig::Validate() const {
  if (!(std::isfinite(command_timeout_s) && command_timeout_s > 0 && command_timeout_s <= 10)) {
    throw ConfigError("CommandArbiterConfig.command_timeout_s must be in (0, 10] s (got " +
                      std::to_string(command_timeout_s) + ")");
  }
  if (!(std::isfinite(max_future_stamp_s) && max_future_stamp_s >= 0 && max_future_stamp_s <= 1)) {
    throw ConfigError("CommandArbiterConfig.max_future_stamp_s must be in [0, 1] s (got " +
                      std::to_string(max_future_stamp_s) + ")");
  }
}

CommandArbiterConfig CommandArbiterConfig::FromConfig(const ConfigNode& node) {
  CommandArbiterConfig c;
  c.command_timeout_s = node.GetInRange<double>("command_timeout_s", 1e-3, 10.0, c.command_timeout_s);
  c.max_future_stamp_s = node.GetInRange<double>("max_future_stamp_s", 0.0, 1.0, c.max_future_stamp_s);
  const std::string mode = node.Get<std::string>("mode", ToString(c.initial_mode));
  try {
    c.initial_mode = ParseDriveMode(mode);
  } catch (const std::invalid_argument& error) {
    throw node.Error("mode", error.what());
  }
  c.Validate();
  return c;
}

CommandArbiter::CommandArbiter(const CommandArbiterConfig& config)
    : config_(config), mode_(config.initial_mode) {
  config_.Validate();
  timeout_ns_ = SecondsToNs(config_.command_timeout_s);
  max_future_ns_ = SecondsToNs(config_.max_future_stamp_s);
}

Nanoseconds CommandArbiter::Advance(Nanoseconds now_ns) {
  if (now_ns_ && now_ns < *now_ns_) {
    ++counters_.clock_backwards;
    return *now_ns_;
  }
  now_ns_ = now_ns;
  return now_ns;
}

bool CommandArbiter::Allowed(DriveSource source) const {
  return source == DriveSource::kHuman || (IsKnownSource(source) && source == AutomaticSource(mode_));
}

bool CommandArbiter::Fresh(const Latest& latest, Nanoseconds now_ns) const {
  return latest.request.has_value() && now_ns - latest.effective_ns < timeout_ns_;
}

SubmitResult CommandArbiter::Submit(const DriveRequest& request, Nanoseconds now_ns) {
  now_ns = Advance(now_ns);
  const auto reject = [](std::uint64_t& counter, SubmitResult result) {
    ++counter;
    return result;
  };
  if (!std::isfinite(request.steer) || !std::isfinite(request.throttle) || !std::isfinite(request.brake)) {
    return reject(counters_.non_finite, SubmitResult::kNonFinite);
  }
  if (std::abs(request.steer) > 1 || request.throttle < 0 || request.throttle > 1 || request.brake < 0 ||
      request.brake > 1) {
    return reject(counters_.out_of_range, SubmitResult::kOutOfRange);
  }
  if (!Allowed(request.source)) return reject(counters_.source_not_allowed, SubmitResult::kSourceNotAllowed);
  // Compare by differences of int64 that cannot overflow for any sane pair of clocks; a stamp
  // hundreds of years off still compares correctly except at the int64 extremes.
  if (request.stamp_ns > now_ns && request.stamp_ns - now_ns > max_future_ns_) {
    return reject(counters_.future_stamp, SubmitResult::kFutureStamp);
  }
  if (request.stamp_ns <= now_ns && now_ns - request.stamp_ns >= timeout_ns_) {
    return reject(counters_.stale, SubmitResult::kStale);
  }
  Latest& latest = latest_[Index(request.source)];
  if (latest.last_stamp_ns && request.stamp_ns <= *latest.last_stamp_ns) {
    return reject(counters_.stamp_not_increasing, SubmitResult::kStampNotIncreasing);
  }
  latest.request = request;
  latest.effective_ns = std::min(request.stamp_ns, now_ns);
  latest.last_stamp_ns = request.stamp_ns;
  ++counters_.accepted;
  ++counters_.accepted_by_source[Index(request.source)];
  return SubmitResult::kAccepted;
}

void CommandArbiter::ForgetCommands(bool keep_allowed) {
  for (std::size_t i = 0; i < latest_.size(); ++i) {
    if (keep_allowed && Allowed(static_cast<DriveSource>(i))) continue;
    latest_[i].request.reset();
  }
}

void CommandArbiter::SetMode(DriveMode mode) {
  if (mode == mode_) return;
  mode_ = mode;
  ForgetCommands(/*keep_allowed=*/true);
  last_state_ = ArbiterState::kNoCommand;  // a new source must first send something
}

void CommandArbiter::SetEmergencyStop(bool engaged, const std::string& reason) {
  if (engaged) {
    if (!estop_engaged_) ++counters_.estop_engagements;
    estop_engaged_ = true;
    estop_reason_ = reason;
    return;
  }
  if (!estop_engaged_) return;
  estop_engaged_ = false;
  estop_reason_.clear();
  ForgetCommands(/*keep_allowed=*/false);
  last_state_ = ArbiterState::kNoCommand;
}

ArbiterOutput CommandArbiter::Brake(ArbiterState state, std::string reason) const {
  ArbiterOutput out;
  out.applied.steer = held_steer_;
  out.applied.throttle = 0;
  out.applied.brake = 1;
  out.source = DriveSource::kSafety;
  out.state = state;
  out.reason = std::move(reason);
  return out;
}

ArbiterOutput CommandArbiter::Output(Nanoseconds now_ns) {
  now_ns = Advance(now_ns);
  if (estop_engaged_) {
    last_state_ = ArbiterState::kEstop;
    return Brake(ArbiterState::kEstop, "emergency stop: " + (estop_reason_.empty() ? "(no reason given)" : estop_reason_));
  }

  const Latest& human = latest_[Index(DriveSource::kHuman)];
  const DriveSource automatic = AutomaticSource(mode_);
  const Latest* driver = nullptr;
  if (Fresh(human, now_ns)) {
    driver = &human;
  } else if (automatic != DriveSource::kUnknown && Fresh(latest_[Index(automatic)], now_ns)) {
    driver = &latest_[Index(automatic)];
  }

  if (driver != nullptr) {
    const DriveRequest& r = *driver->request;
    ArbiterOutput out;
    out.applied.steer = r.steer;
    out.applied.throttle = r.throttle;
    out.applied.brake = r.brake;
    out.source = r.source;
    out.command = r.command;
    out.state = ArbiterState::kDriving;
    out.reason = std::string(ToString(r.source)) + " in control (mode " + ToString(mode_) + ")";
    held_steer_ = r.steer;
    last_state_ = ArbiterState::kDriving;
    return out;
  }

  // Nobody fresh. The selected source is the automatic one, or the human in kManual.
  const DriveSource selected = automatic == DriveSource::kUnknown ? DriveSource::kHuman : automatic;
  const Latest& latest = latest_[Index(selected)];
  if (!latest.request) {
    last_state_ = ArbiterState::kNoCommand;
    return Brake(ArbiterState::kNoCommand, std::string("no command from ") + ToString(selected) + " yet (mode " +
                                               ToString(mode_) + "): braking");
  }
  if (last_state_ == ArbiterState::kDriving) ++counters_.watchdog_trips;
  last_state_ = ArbiterState::kWatchdogStop;
  return Brake(ArbiterState::kWatchdogStop, std::string("watchdog: no ") + ToString(selected) + " command for " +
                                                Seconds(now_ns - latest.effective_ns) + " (timeout " +
                                                Seconds(timeout_ns_) + "): braking");
}

}  // namespace svr::gateway
