#include "svr/policy/teleop.h"

#include <fcntl.h>
#include <linux/joystick.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace svr::policy {
namespace {

static_assert(sizeof(js_event) == 8, "js_event is 8 bytes on every Linux ABI");

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

constexpr double kAxisFullScale = 32767.0;

}  // namespace

bool JoystickState::Apply(const JoystickEvent& event) {
  const std::uint8_t type = event.type & static_cast<std::uint8_t>(~JS_EVENT_INIT);
  if (event.number >= kMaxInputs || (type != JS_EVENT_AXIS && type != JS_EVENT_BUTTON)) return false;
  const std::size_t n = event.number;
  if (type == JS_EVENT_AXIS) {
    if (axes.size() <= n) {
      axes.resize(n + 1, 0);
      axis_seen.resize(n + 1, false);
    }
    axes[n] = event.value;
    axis_seen[n] = true;
  } else {
    if (buttons.size() <= n) buttons.resize(n + 1, false);
    buttons[n] = event.value != 0;
  }
  ++events;
  return true;
}

std::int16_t JoystickState::Axis(int index) const {
  return index >= 0 && static_cast<std::size_t>(index) < axes.size() ? axes[index] : 0;
}

bool JoystickState::AxisSeen(int index) const {
  return index >= 0 && static_cast<std::size_t>(index) < axis_seen.size() && axis_seen[index];
}

bool JoystickState::Button(int index) const {
  return index >= 0 && static_cast<std::size_t>(index) < buttons.size() && buttons[index];
}

void TeleopConfig::Validate() const {
  const auto index = [](int value, const char* name) {
    if (value < -1 || value >= JoystickState::kMaxInputs) {
      throw std::invalid_argument(std::string("TeleopConfig.") + name + " must be -1 (unused) or in [0, " +
                                  std::to_string(JoystickState::kMaxInputs) + "), got " + std::to_string(value));
    }
  };
  index(steer_axis, "steer_axis");
  index(throttle_axis, "throttle_axis");
  index(brake_axis, "brake_axis");
  index(estop_button, "estop_button");
  index(mode_button, "mode_button");
  index(reverse_button, "reverse_button");
  const auto fraction = [](double value, const char* name) {
    if (!(value >= 0 && value < 0.5)) {
      throw std::invalid_argument(std::string("TeleopConfig.") + name + " must be in [0, 0.5), got " + Number(value));
    }
  };
  fraction(steer_deadzone, "steer_deadzone");
  fraction(pedal_deadzone, "pedal_deadzone");
  if (!(steer_gain > 0) || !std::isfinite(steer_gain)) {
    throw std::invalid_argument("TeleopConfig.steer_gain must be > 0, got " + Number(steer_gain));
  }
  const auto pedal = [](const PedalRange& range, const char* name) {
    const auto in_range = [](int v) { return v >= -32768 && v <= 32767; };
    if (range.released == range.pressed || !in_range(range.released) || !in_range(range.pressed)) {
      throw std::invalid_argument(std::string("TeleopConfig.") + name +
                                  ": released and pressed must be different raw values in [-32768, 32767], got " +
                                  std::to_string(range.released) + " and " + std::to_string(range.pressed));
    }
  };
  pedal(throttle, "throttle");
  pedal(brake, "brake");
}

TeleopMapping::TeleopMapping(const TeleopConfig& config) : config_(config) { config_.Validate(); }

double TeleopMapping::Pedal(int raw, const PedalRange& range, double deadzone) {
  const double travel = (static_cast<double>(raw) - range.released) / (range.pressed - range.released);
  const double clamped = std::clamp(travel, 0.0, 1.0);
  if (clamped <= deadzone) return 0;
  return (clamped - deadzone) / (1 - deadzone);
}

TeleopOutput TeleopMapping::Map(const JoystickState& state) {
  TeleopOutput out;
  // Steering: deadzone around the centre, rescaled so full scale still reaches full lock.
  double steer = std::clamp(state.Axis(config_.steer_axis) / kAxisFullScale, -1.0, 1.0);
  if (config_.invert_steer) steer = -steer;
  const double magnitude = std::abs(steer);
  steer = magnitude <= config_.steer_deadzone
              ? 0.0
              : std::copysign((magnitude - config_.steer_deadzone) / (1 - config_.steer_deadzone), steer);
  out.command.steer = std::clamp(steer * config_.steer_gain, -1.0, 1.0);
  // Pedals count as released until they report: the kernel says 0 (half travel) before that.
  out.command.throttle = state.AxisSeen(config_.throttle_axis)
                             ? Pedal(state.Axis(config_.throttle_axis), config_.throttle, config_.pedal_deadzone)
                             : 0.0;
  out.command.brake = state.AxisSeen(config_.brake_axis)
                          ? Pedal(state.Axis(config_.brake_axis), config_.brake, config_.pedal_deadzone)
                          : 0.0;
  out.command.reverse = state.Button(config_.reverse_button);
  if (state.Button(config_.estop_button)) estop_latched_ = true;
  out.estop = estop_latched_;
  if (out.estop) {
    out.command.throttle = 0;
    out.command.brake = 1;
  }
  const bool mode_down = state.Button(config_.mode_button);
  out.mode_toggled = mode_down && !mode_was_down_;
  mode_was_down_ = mode_down;
  return out;
}

TeleopSession::TeleopSession(const TeleopConfig& config) : mapping_(config) {}

TeleopStep TeleopSession::Step(const JoystickState& state) {
  const TeleopOutput output = mapping_.Map(state);
  TeleopStep step;
  step.command = output.command;
  if (output.estop && !estop_sent_) {
    step.send_estop = true;
    estop_sent_ = true;
  }
  if (output.mode_toggled) {
    manual_mode_ = !manual_mode_;
    step.manual_mode = manual_mode_;
  }
  return step;
}

JoystickReader JoystickReader::Open(const std::string& device) {
  const int fd = ::open(device.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error("cannot open joystick " + device + ": " + std::strerror(errno));
  }
  return JoystickReader(fd);
}

JoystickReader::JoystickReader(int fd) : fd_(fd) {
  if (fd < 0) throw std::invalid_argument("JoystickReader: invalid file descriptor " + std::to_string(fd));
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    const std::string error = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("JoystickReader: cannot make fd non-blocking: " + error);
  }
}

JoystickReader::~JoystickReader() {
  if (fd_ >= 0) ::close(fd_);
}

JoystickReader::JoystickReader(JoystickReader&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      state_(std::move(other.state_)),
      pending_(std::move(other.pending_)),
      malformed_(other.malformed_),
      short_reads_(other.short_reads_),
      disconnected_(other.disconnected_) {}

JoystickReader& JoystickReader::operator=(JoystickReader&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    state_ = std::move(other.state_);
    pending_ = std::move(other.pending_);
    malformed_ = other.malformed_;
    short_reads_ = other.short_reads_;
    disconnected_ = other.disconnected_;
  }
  return *this;
}

int JoystickReader::Poll() {
  if (fd_ < 0 || disconnected_) return 0;
  int applied = 0;
  unsigned char buffer[64 * sizeof(js_event)];
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == ENODEV) disconnected_ = true;
      break;  // EAGAIN: nothing more now; other errors: try again next poll
    }
    if (n == 0) {
      disconnected_ = true;
      break;
    }
    pending_.insert(pending_.end(), buffer, buffer + n);
    std::size_t offset = 0;
    while (pending_.size() - offset >= sizeof(js_event)) {
      js_event raw;
      std::memcpy(&raw, pending_.data() + offset, sizeof(raw));
      offset += sizeof(raw);
      const JoystickEvent event{raw.time, raw.value, raw.type, raw.number};
      if (state_.Apply(event)) {
        ++applied;
      } else {
        ++malformed_;
      }
    }
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(offset));
    if (!pending_.empty()) ++short_reads_;
  }
  return applied;
}

}  // namespace svr::policy
