#pragma once

// A human driver through a Linux joystick or steering wheel (the real-hardware path of
// DESIGN.md "The two worlds"): JoystickReader parses the kernel's js_event records
// (linux/joystick.h) from /dev/input/jsN without blocking, TeleopMapping turns axis and button
// values into a normalised ActuatorCommand. No DDS; the policy node publishes the result with
// SOURCE_HUMAN.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "svr/vehicle/bicycle.h"

namespace svr::policy {

/// One record as the kernel sends it (mirrors struct js_event).
struct JoystickEvent {
  std::uint32_t time_ms = 0;  ///< event timestamp, ms
  std::int16_t value = 0;     ///< axis -32767..32767, button 0/1
  std::uint8_t type = 0;      ///< JS_EVENT_BUTTON 0x01 | JS_EVENT_AXIS 0x02, | JS_EVENT_INIT 0x80
  std::uint8_t number = 0;    ///< axis or button index
};

/// The latest value of every axis and button, and which axes have reported at all.
struct JoystickState {
  std::vector<std::int16_t> axes;
  std::vector<bool> axis_seen;  ///< the kernel reports an untouched pedal as 0 (half pressed!)
  std::vector<bool> buttons;
  std::uint64_t events = 0;     ///< applied events

  /// Most axes/buttons a device may report; larger numbers are malformed.
  static constexpr int kMaxInputs = 256;

  /// Applies one event. Returns false (and changes nothing) for an unknown type or a number
  /// >= kMaxInputs.
  bool Apply(const JoystickEvent& event);
  /// Axis value, or 0 if it never reported.
  std::int16_t Axis(int index) const;
  bool AxisSeen(int index) const;
  bool Button(int index) const;
};

/// Raw axis values of a pedal at rest and fully pressed. A Logitech G29's pedals each span
/// the whole axis: released +32767, pressed -32767.
struct PedalRange {
  int released = 32767;
  int pressed = -32767;
};

/// How a device's axes and buttons drive the car. Defaults: a Logitech G29 as the Linux
/// hid-logitech driver exposes it (wheel axis 0, throttle axis 2, brake axis 3; left on the
/// wheel is negative). Indices -1 disable an input. Buttons: "cross" 0 as e-stop, "square" 1
/// toggles the drive mode (assumption: check with jstest and override per device).
struct TeleopConfig {
  int steer_axis = 0;
  bool invert_steer = true;      ///< raw negative (wheel left) -> steer positive (left)
  double steer_deadzone = 0.02;  ///< fraction of full scale ignored around the centre, [0, 0.5)
  /// Fraction of full lock per unit of wheel travel, > 0. The G29 turns 900 deg lock to lock;
  /// 1.0 maps that onto the LIMO's full steer.
  double steer_gain = 1.0;
  int throttle_axis = 2;
  PedalRange throttle;
  int brake_axis = 3;
  PedalRange brake;
  double pedal_deadzone = 0.03;  ///< fraction of pedal travel ignored at rest, [0, 0.5)
  int estop_button = 0;
  int mode_button = 1;
  int reverse_button = -1;       ///< held: reverse gear

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// The result of one mapping.
struct TeleopOutput {
  vehicle::ActuatorCommand command;
  /// The e-stop is latched: pressed once, full brake until ResetEStop().
  bool estop = false;
  /// The mode button went down since the last Map call (an edge, reported once).
  bool mode_toggled = false;
};

/// Maps joystick state to actuator commands. Deterministic; keeps the e-stop latch and the
/// mode button's last value.
class TeleopMapping {
 public:
  /// @throws std::invalid_argument if config.Validate() does.
  explicit TeleopMapping(const TeleopConfig& config = {});

  TeleopOutput Map(const JoystickState& state);
  void ResetEStop() { estop_latched_ = false; }
  const TeleopConfig& config() const { return config_; }

  /// One pedal in [0, 1] from its raw value (0 for an axis that never reported).
  static double Pedal(int raw, const PedalRange& range, double deadzone);

 private:
  TeleopConfig config_;
  bool estop_latched_ = false;
  bool mode_was_down_ = false;
};

/// What the teleop driver does at one tick.
struct TeleopStep {
  vehicle::ActuatorCommand command;
  /// The e-stop latch is on and no emergency stop was sent yet this session: send one now.
  bool send_estop = false;
  /// The mode button went down: the drive mode to request now (true = manual, false = back
  /// to the expert); nullopt when the button did not go down.
  std::optional<bool> manual_mode;
};

/// The teleop driver's memory across ticks: the mapping with its e-stop latch, whether the
/// emergency stop was sent, and the drive mode the mode button toggles (starting automatic).
class TeleopSession {
 public:
  /// @throws std::invalid_argument if config.Validate() does.
  explicit TeleopSession(const TeleopConfig& config);

  /// Maps @p state (TeleopMapping::Map) and says what to send besides the command.
  TeleopStep Step(const JoystickState& state);

 private:
  TeleopMapping mapping_;
  bool estop_sent_ = false;
  bool manual_mode_ = false;
};

/// Reads js_event records from a file descriptor without blocking.
class JoystickReader {
 public:
  /// Opens @p device (e.g. "/dev/input/js0") read-only and non-blocking.
  /// @throws std::runtime_error naming the device and the system error.
  static JoystickReader Open(const std::string& device);
  /// Takes ownership of @p fd (a device, pipe or socket) and makes it non-blocking.
  /// @throws std::invalid_argument if fd < 0; std::runtime_error if fcntl fails.
  explicit JoystickReader(int fd);
  ~JoystickReader();
  JoystickReader(JoystickReader&& other) noexcept;
  JoystickReader& operator=(JoystickReader&& other) noexcept;
  JoystickReader(const JoystickReader&) = delete;
  JoystickReader& operator=(const JoystickReader&) = delete;

  /// Reads everything available now and applies each complete record to state(). A record
  /// split across reads is reassembled; events of unknown type or index are counted in
  /// malformed_events() and skipped. Returns the number of events applied.
  int Poll();

  const JoystickState& state() const { return state_; }
  std::uint64_t malformed_events() const { return malformed_; }
  /// Reads that ended inside a record (completed by a later read).
  std::uint64_t short_reads() const { return short_reads_; }
  /// The other end closed or the device went away (EOF, ENODEV); Poll then returns 0.
  bool disconnected() const { return disconnected_; }

 private:
  int fd_ = -1;
  JoystickState state_;
  std::vector<unsigned char> pending_;  // bytes of an incomplete record
  std::uint64_t malformed_ = 0;
  std::uint64_t short_reads_ = 0;
  bool disconnected_ = false;
};

}  // namespace svr::policy
