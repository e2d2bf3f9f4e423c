// The policy service's teleop driver reads a Linux joystick device (here a FIFO carrying
// js_event records, as /dev/input/js0 would) and drives as the human: DriveCommand with
// source HUMAN, and its e-stop button latches the gateway's emergency stop.
#include <fcntl.h>
#include <linux/joystick.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include "policy_node.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/EmergencyStop.h"
#include "test_domain.h"

namespace svr::testing {
namespace {

void Send(int fd, std::uint8_t type, std::uint8_t number, std::int16_t value) {
  js_event event{};
  event.type = type;
  event.number = number;
  event.value = value;
  ASSERT_EQ(::write(fd, &event, sizeof(event)), static_cast<ssize_t>(sizeof(event)));
}

TEST(PolicyTeleop, JoystickDrivesAsTheHumanAndItsButtonLatchesTheEmergencyStop) {
  UsePrivateDomain();
  const std::string fifo = ::testing::TempDir() + "/svr_js_" + std::to_string(::getpid());
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);

  dds::NodeOptions options;
  options.name = "svr_policy";
  dds::Node node(options);  // system clock: a human at a wheel
  policy::PolicyNodeConfig config =
      policy::PolicyNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/policy.yaml");
  config.driver = "teleop";
  config.joystick_device = fifo;
  policy::PolicyNode policy(node, config);
  const int writer = ::open(fifo.c_str(), O_WRONLY);
  ASSERT_GE(writer, 0);

  dds::NodeOptions observer_options;
  observer_options.name = "observer";
  dds::Node observer(observer_options);
  std::mutex mutex;
  std::optional<svr_msgs::msg::DriveCommand> command;
  std::optional<svr_msgs::msg::EmergencyStop> estop;
  auto commands = observer.CreateSubscription<svr_msgs::msg::DriveCommand>(
      dds::topics::kDriveCommand, dds::QosOf(dds::topics::kDriveCommand),
      [&](const svr_msgs::msg::DriveCommand& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        command = message;
      });
  auto stops = observer.CreateSubscription<svr_msgs::msg::EmergencyStop>(
      dds::topics::kEmergencyStop, dds::QosOf(dds::topics::kEmergencyStop),
      [&](const svr_msgs::msg::EmergencyStop& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        estop = message;
      });

  std::atomic<bool> stop{false};
  std::thread runner([&] { policy.Run(stop); });
  // A G29: wheel a quarter left, accelerator floored, brake released (pedals read 32767 at rest).
  Send(writer, JS_EVENT_AXIS, 0, -8192);
  Send(writer, JS_EVENT_AXIS, 2, -32767);
  Send(writer, JS_EVENT_AXIS, 3, 32767);
  EXPECT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return command && command->throttle() > 0.9F;
  }));
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_TRUE(command.has_value());
    EXPECT_EQ(command->source(), svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
    EXPECT_NEAR(command->steer(), 0.25F, 0.03F);  // inverted: wheel left is steer positive
    EXPECT_LT(command->brake(), 0.05F);
    EXPECT_FALSE(estop.has_value());
  }
  Send(writer, JS_EVENT_BUTTON, 0, 1);  // the e-stop button
  EXPECT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return estop.has_value();
  }));
  {
    std::lock_guard<std::mutex> lock(mutex);
    ASSERT_TRUE(estop.has_value());
    EXPECT_TRUE(estop->engaged());
  }
  stop = true;
  runner.join();
  ::close(writer);
  ::unlink(fifo.c_str());
}

}  // namespace
}  // namespace svr::testing
