#pragma once

// Drive-command arbitration: the robot's last line of safety. Every drive command (human,
// expert, learned policy) passes through one CommandArbiter before it reaches the actuators;
// the arbiter decides whose command drives, and brakes the robot to a stop when nobody valid
// is in control.
//
// Rules, in order of precedence (Output):
//  1. an engaged emergency stop wins: full brake, zero throttle, steer held (state kEstop).
//     It latches: fresh commands do not release it, only SetEmergencyStop(false, ...).
//  2. a fresh human command drives, whatever the mode (the human always wins);
//  3. a fresh command of the mode's automatic source drives (expert in kAutoExpert, policy in
//     kAutoPolicy; kManual has none);
//  4. otherwise brake to a stop, steer held: kNoCommand if the selected source sent nothing
//     valid since the arbiter started, the mode changed or the estop was cleared, else
//     kWatchdogStop (its last command went stale).
//
// Freshness. A command's effective time is min(stamp, arrival time): a stamp slightly in the
// future (within max_future_stamp) does not buy extra time. It is fresh at time `now` while
// now - effective_time < command_timeout, so a command stamped and received at t drives for
// now in [t, t + timeout) and the watchdog trips at exactly t + timeout. Stamps and `now` must
// come from the same clock (simulation time under the sim source, system time on a robot).
//
// Rejection (Submit), each counted in ArbiterCounters and returned as the SubmitResult:
// non-finite fields; steer outside [-1, 1], throttle or brake outside [0, 1]; sources the mode
// does not allow (kUnknown and kSafety are never accepted: kSafety marks the arbiter's own
// output); stamps more than max_future_stamp ahead of now; stamps already older than
// command_timeout on arrival; stamps not after the last accepted stamp of the same source
// (backwards or repeated). A rejected command never changes the output.
//
// What it cannot enforce: that the stamps really come from the clock `now` comes from, and
// that Output is called often enough — the node must call it at its control rate.
//
// Not thread-safe: the node serializes calls (one executor thread or a mutex).

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "svr/base/config.h"
#include "svr/base/time.h"
#include "svr/scenario/route.h"
#include "svr/vehicle/bicycle.h"

namespace svr::gateway {

/// Who produced a drive command. Values match svr_msgs DriveCommand SOURCE_* constants.
enum class DriveSource : std::uint8_t {
  kUnknown = 0,
  kHuman = 1,
  kExpert = 2,
  kPolicy = 3,
  kSafety = 4,  ///< the arbiter itself (watchdog, estop, no command); never accepted as input
};

/// The high-level route command (CIL branch): the route planner's, values as DriveCommand's.
using HighLevelCommand = scenario::HighLevelCommand;

/// Which automatic source may drive (the human may always drive).
enum class DriveMode : std::uint8_t {
  kManual = 0,      ///< human only
  kAutoExpert = 1,  ///< expert (privileged-state driver), human overrides
  kAutoPolicy = 2,  ///< learned policy, human overrides
};

/// Why the arbiter's output is what it is.
enum class ArbiterState : std::uint8_t {
  kDriving = 0,       ///< a fresh, valid command is applied
  kWatchdogStop = 1,  ///< the selected source's last command is stale: braking
  kEstop = 2,         ///< emergency stop engaged (latched): braking
  kNoCommand = 3,     ///< the selected source has sent nothing valid yet: braking
};

/// Outcome of one Submit.
enum class SubmitResult : std::uint8_t {
  kAccepted = 0,
  kNonFinite,         ///< steer, throttle or brake NaN or infinite
  kOutOfRange,        ///< |steer| > 1, throttle or brake outside [0, 1]
  kSourceNotAllowed,  ///< source not allowed by the mode, or kUnknown / kSafety / invalid value
  kFutureStamp,       ///< stamp > now + max_future_stamp
  kStale,             ///< now - stamp >= command_timeout on arrival
  kStampNotIncreasing,  ///< stamp <= the last accepted stamp of the same source
};

const char* ToString(DriveSource source);
const char* ToString(DriveMode mode);
const char* ToString(ArbiterState state);
const char* ToString(SubmitResult result);

/// "manual", "auto_expert", "auto_policy" (as in config files and the mode topic).
/// @throws std::invalid_argument naming the text and the accepted names.
DriveMode ParseDriveMode(const std::string& text);

/// One drive command as submitted (a DriveCommand message, converted by the node).
struct DriveRequest {
  DriveSource source = DriveSource::kUnknown;
  double steer = 0;     ///< [-1, 1], positive turns left
  double throttle = 0;  ///< [0, 1]
  double brake = 0;     ///< [0, 1]
  HighLevelCommand command = HighLevelCommand::kFollowLane;
  Nanoseconds stamp_ns = 0;  ///< when the sender produced it (header stamp)
};

/// Rejection and acceptance counts since construction. Monotonic; never reset.
struct ArbiterCounters {
  std::uint64_t accepted = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t source_not_allowed = 0;
  std::uint64_t future_stamp = 0;
  std::uint64_t stale = 0;
  std::uint64_t stamp_not_increasing = 0;
  /// Output or Submit called with a `now` earlier than a previous call's; the arbiter keeps
  /// using the latest `now` it saw (its time never runs backwards).
  std::uint64_t clock_backwards = 0;
  std::uint64_t watchdog_trips = 0;  ///< transitions kDriving -> kWatchdogStop
  std::uint64_t estop_engagements = 0;  ///< SetEmergencyStop(true) while not engaged
  /// Accepted commands per source, indexed by the DriveSource value (0..4).
  std::array<std::uint64_t, 5> accepted_by_source{};

  /// Sum of all rejection counters.
  std::uint64_t rejected() const {
    return non_finite + out_of_range + source_not_allowed + future_stamp + stale + stamp_not_increasing;
  }
};

struct CommandArbiterConfig {
  /// A command drives for this long after its effective time, s, in (0, 10]. 200 ms is four
  /// periods of a 20 Hz driver: one or two lost messages do not stop the robot, a dead
  /// driver stops it within 0.2 s plus the braking distance (0.25 m from 1 m/s at 2 m/s^2).
  double command_timeout_s = 0.2;
  /// Largest accepted stamp ahead of `now`, s, in [0, 1]: clock skew between machines.
  double max_future_stamp_s = 0.05;
  DriveMode initial_mode = DriveMode::kManual;

  /// @throws svr::ConfigError naming the field and its value if a value is out of range.
  void Validate() const;

  /// Reads keys command_timeout_s, max_future_stamp_s, mode (manual | auto_expert |
  /// auto_policy) from `node`, defaults for absent keys, then Validate().
  /// @throws svr::ConfigError naming file, key and line for a bad value.
  static CommandArbiterConfig FromConfig(const ConfigNode& node);
};

/// What the actuators get.
struct ArbiterOutput {
  vehicle::ActuatorCommand applied;  ///< reverse is always false (DriveCommand has no gear)
  DriveSource source = DriveSource::kSafety;  ///< whose command is applied; kSafety when braking
  HighLevelCommand command = HighLevelCommand::kFollowLane;  ///< of the applied command
  ArbiterState state = ArbiterState::kNoCommand;
  std::string reason;  ///< operator-facing sentence, e.g. "watchdog: no policy command for 0.250 s"
};

class CommandArbiter {
 public:
  /// @throws svr::ConfigError if config.Validate() does.
  explicit CommandArbiter(const CommandArbiterConfig& config = {});

  /// Offers a command received at `now_ns`. Accepted commands become their source's latest.
  SubmitResult Submit(const DriveRequest& request, Nanoseconds now_ns);

  /// Selects the automatic source. Forgets the latest command of every source the new mode
  /// does not allow, so a source never drives on a command it sent before it was allowed.
  /// Setting the current mode again changes nothing.
  void SetMode(DriveMode mode);
  DriveMode mode() const { return mode_; }

  /// `engaged` true engages the emergency stop (a new reason replaces the old one while
  /// engaged); false is the explicit clear — the only way out. Clearing forgets every
  /// source's latest command: after a stop, driving resumes only on a command that arrives
  /// after the clear. Call it with false only on an explicit operator reset, never because a
  /// level signal ("estop not pressed") was seen.
  void SetEmergencyStop(bool engaged, const std::string& reason);
  bool emergency_stop_engaged() const { return estop_engaged_; }

  /// The command to apply at `now_ns` (see the rules in the file comment).
  ArbiterOutput Output(Nanoseconds now_ns);

  const ArbiterCounters& counters() const { return counters_; }
  const CommandArbiterConfig& config() const { return config_; }

 private:
  struct Latest {
    std::optional<DriveRequest> request;  // the latest accepted command, if not forgotten
    Nanoseconds effective_ns = 0;          // min(stamp, arrival)
    std::optional<Nanoseconds> last_stamp_ns;  // for the ordering check; survives forgetting
  };

  bool Allowed(DriveSource source) const;
  bool Fresh(const Latest& latest, Nanoseconds now_ns) const;
  Nanoseconds Advance(Nanoseconds now_ns);
  ArbiterOutput Brake(ArbiterState state, std::string reason) const;
  void ForgetCommands(bool keep_allowed);

  CommandArbiterConfig config_;
  Nanoseconds timeout_ns_;
  Nanoseconds max_future_ns_;
  DriveMode mode_;
  bool estop_engaged_ = false;
  std::string estop_reason_;
  std::array<Latest, 5> latest_{};  // by DriveSource value
  std::optional<Nanoseconds> now_ns_;  // the latest `now` seen
  double held_steer_ = 0;              // the last applied steer, held while braking
  ArbiterState last_state_ = ArbiterState::kNoCommand;
  ArbiterCounters counters_;
};

}  // namespace svr::gateway
