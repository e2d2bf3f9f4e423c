// TeleopMapping (axes and buttons to ActuatorCommand, G29 pedal ranges, deadzones, e-stop latch,
// mode edge) and JoystickReader (js_event records from a pipe, split records, malformed events,
// end of stream), and TeleopSession (the e-stop sent once, the mode toggled per button press).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/joystick.h>
#include <unistd.h>

#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include "svr/policy/teleop.h"

namespace svr::policy {
namespace {

using ::testing::HasSubstr;

JoystickState G29(int wheel, int throttle, int brake) {
  JoystickState state;
  state.Apply({0, static_cast<std::int16_t>(wheel), JS_EVENT_AXIS, 0});
  state.Apply({0, static_cast<std::int16_t>(throttle), JS_EVENT_AXIS, 2});
  state.Apply({0, static_cast<std::int16_t>(brake), JS_EVENT_AXIS, 3});
  return state;
}

TEST(TeleopMapping, MapsG29PedalsOverTheirWholeAxis) {
  TeleopMapping mapping;
  // Released +32767 -> 0, pressed -32767 -> 1; half travel (raw 0) is 0.5 of the travel,
  // (0.5 - 0.03) / 0.97 after the 3 % deadzone.
  EXPECT_DOUBLE_EQ(mapping.Map(G29(0, 32767, 32767)).command.throttle, 0);
  EXPECT_DOUBLE_EQ(mapping.Map(G29(0, -32767, 32767)).command.throttle, 1);
  EXPECT_NEAR(mapping.Map(G29(0, 0, 32767)).command.throttle, 0.47 / 0.97, 1e-9);
  EXPECT_DOUBLE_EQ(mapping.Map(G29(0, 32767, -32767)).command.brake, 1);
  // A pedal resting just below released is inside the deadzone.
  EXPECT_DOUBLE_EQ(mapping.Map(G29(0, 32000, 32767)).command.throttle, 0);
}

TEST(TeleopMapping, PedalsThatNeverReportedCountAsReleased) {
  TeleopMapping mapping;
  JoystickState state;
  state.Apply({0, 0, JS_EVENT_AXIS | JS_EVENT_INIT, 0});  // only the wheel reported
  const TeleopOutput out = mapping.Map(state);
  EXPECT_EQ(out.command.throttle, 0);
  EXPECT_EQ(out.command.brake, 0);
}

TEST(TeleopMapping, SteersLeftForANegativeWheelWithADeadzone) {
  TeleopMapping mapping;
  EXPECT_DOUBLE_EQ(mapping.Map(G29(-32767, 32767, 32767)).command.steer, 1);   // full left
  EXPECT_DOUBLE_EQ(mapping.Map(G29(32767, 32767, 32767)).command.steer, -1);
  EXPECT_DOUBLE_EQ(mapping.Map(G29(500, 32767, 32767)).command.steer, 0);      // 1.5 % < 2 %
  EXPECT_NEAR(mapping.Map(G29(-16384, 32767, 32767)).command.steer, (16384 / 32767.0 - 0.02) / 0.98, 1e-9);
  TeleopConfig config;
  config.invert_steer = false;
  EXPECT_DOUBLE_EQ(TeleopMapping(config).Map(G29(-32767, 32767, 32767)).command.steer, -1);
}

TEST(TeleopMapping, EStopLatchesFullBrakeAndModeButtonReportsEdges) {
  TeleopMapping mapping;
  JoystickState state = G29(0, -32767, 32767);
  state.Apply({0, 1, JS_EVENT_BUTTON, 0});  // e-stop down
  TeleopOutput out = mapping.Map(state);
  EXPECT_TRUE(out.estop);
  EXPECT_EQ(out.command.throttle, 0);
  EXPECT_EQ(out.command.brake, 1);
  state.Apply({0, 0, JS_EVENT_BUTTON, 0});  // released: still latched
  EXPECT_TRUE(mapping.Map(state).estop);
  mapping.ResetEStop();
  EXPECT_FALSE(mapping.Map(state).estop);
  EXPECT_DOUBLE_EQ(mapping.Map(state).command.throttle, 1);
  state.Apply({0, 1, JS_EVENT_BUTTON, 1});  // mode down
  EXPECT_TRUE(mapping.Map(state).mode_toggled);
  EXPECT_FALSE(mapping.Map(state).mode_toggled);  // held: no new edge
  state.Apply({0, 0, JS_EVENT_BUTTON, 1});
  EXPECT_FALSE(mapping.Map(state).mode_toggled);
  state.Apply({0, 1, JS_EVENT_BUTTON, 1});
  EXPECT_TRUE(mapping.Map(state).mode_toggled);
}

TEST(TeleopConfig, ValidateNamesTheField) {
  TeleopConfig config;
  config.throttle.pressed = config.throttle.released;
  try {
    TeleopMapping mapping(config);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("TeleopConfig.throttle: released and pressed must be different"));
  }
  config = {};
  config.steer_axis = 300;
  EXPECT_THROW(TeleopMapping{config}, std::invalid_argument);
}

void Write(int fd, const std::vector<js_event>& events) {
  ASSERT_EQ(::write(fd, events.data(), events.size() * sizeof(js_event)),
            static_cast<ssize_t>(events.size() * sizeof(js_event)));
}

js_event Event(std::uint8_t type, std::uint8_t number, std::int16_t value) {
  js_event e{};
  e.time = 1234;
  e.type = type;
  e.number = number;
  e.value = value;
  return e;
}

TEST(JoystickReader, ParsesRecordsFromAPipeReassemblesSplitOnesAndCountsMalformed) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  JoystickReader reader(fds[0]);
  EXPECT_EQ(reader.Poll(), 0);  // nothing yet, and no blocking
  Write(fds[1], {Event(JS_EVENT_AXIS | JS_EVENT_INIT, 0, -1000), Event(JS_EVENT_BUTTON, 3, 1),
                 Event(JS_EVENT_AXIS, 2, 12345)});
  EXPECT_EQ(reader.Poll(), 3);
  EXPECT_EQ(reader.state().Axis(0), -1000);
  EXPECT_EQ(reader.state().Axis(2), 12345);
  EXPECT_TRUE(reader.state().AxisSeen(2));
  EXPECT_FALSE(reader.state().AxisSeen(1));
  EXPECT_TRUE(reader.state().Button(3));
  // Half a record, then the rest.
  const js_event split = Event(JS_EVENT_AXIS, 3, -32767);
  unsigned char bytes[sizeof(js_event)];
  std::memcpy(bytes, &split, sizeof(bytes));
  ASSERT_EQ(::write(fds[1], bytes, 3), 3);
  EXPECT_EQ(reader.Poll(), 0);
  EXPECT_EQ(reader.short_reads(), 1U);
  ASSERT_EQ(::write(fds[1], bytes + 3, sizeof(bytes) - 3), static_cast<ssize_t>(sizeof(bytes) - 3));
  EXPECT_EQ(reader.Poll(), 1);
  EXPECT_EQ(reader.state().Axis(3), -32767);
  // An unknown type is counted and skipped; the next record still parses.
  Write(fds[1], {Event(0x04, 0, 7), Event(JS_EVENT_BUTTON, 0, 1)});
  EXPECT_EQ(reader.Poll(), 1);
  EXPECT_EQ(reader.malformed_events(), 1U);
  EXPECT_TRUE(reader.state().Button(0));
  EXPECT_FALSE(reader.disconnected());
  ::close(fds[1]);
  EXPECT_EQ(reader.Poll(), 0);
  EXPECT_TRUE(reader.disconnected());
}

TEST(JoystickReader, OpenNamesTheDeviceThatIsMissing) {
  try {
    JoystickReader::Open("/nonexistent/js7");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot open joystick /nonexistent/js7: No such file or directory"));
  }
  EXPECT_THROW(JoystickReader(-1), std::invalid_argument);
}

TEST(TeleopSession, SendsTheEmergencyStopOnceWhileTheLatchHolds) {
  TeleopSession session{TeleopConfig{}};
  JoystickState state = G29(0, 32767, 32767);
  EXPECT_FALSE(session.Step(state).send_estop);
  state.Apply({0, 1, JS_EVENT_BUTTON, 0});  // the e-stop button (0) down
  const TeleopStep pressed = session.Step(state);
  EXPECT_TRUE(pressed.send_estop);
  EXPECT_DOUBLE_EQ(pressed.command.brake, 1);  // the latch brakes fully
  state.Apply({0, 0, JS_EVENT_BUTTON, 0});
  const TeleopStep released = session.Step(state);
  EXPECT_FALSE(released.send_estop);           // sent already
  EXPECT_DOUBLE_EQ(released.command.brake, 1);  // still latched
}

TEST(TeleopSession, EachPressOfTheModeButtonTogglesManualThenBackToAutomatic) {
  TeleopSession session{TeleopConfig{}};
  JoystickState state = G29(0, 32767, 32767);
  EXPECT_FALSE(session.Step(state).manual_mode.has_value());
  state.Apply({0, 1, JS_EVENT_BUTTON, 1});  // the mode button (1) down: manual
  EXPECT_EQ(session.Step(state).manual_mode, std::optional<bool>(true));
  EXPECT_FALSE(session.Step(state).manual_mode.has_value());  // held: no new edge
  state.Apply({0, 0, JS_EVENT_BUTTON, 1});
  EXPECT_FALSE(session.Step(state).manual_mode.has_value());
  state.Apply({0, 1, JS_EVENT_BUTTON, 1});  // down again: back to automatic
  EXPECT_EQ(session.Step(state).manual_mode, std::optional<bool>(false));
}

}  // namespace
}  // namespace svr::policy
