// The sensor gateway's replay source: a bag recorded from a robot's drivers (LIMO topic
// names, as `ros2 bag record` writes them) comes out as if it were the robot: /svr/real/...
// topics with the same data, /clock at the recorded time, and only the robot's topics; its
// clouds (large messages) from a thread and a DDS participant of their own.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "gateway_node.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "test_domain.h"

namespace svr::testing {
namespace {

constexpr std::int64_t kStart = 1'700'000'000'000'000'000;
constexpr int kImuCount = 100;  // 0.5 s at 200 Hz
constexpr int kCloudCount = 5;  // 10 Hz
constexpr std::uint32_t kCloudPoints = 6000;  // 16 B each: 96 kB, above PlayOptions::kLargeMessageBytes

std::string WriteRobotBag() {
  const std::string path = ::testing::TempDir() + "/svr_replay_bag_" + std::to_string(::getpid());
  std::filesystem::remove_all(path);
  bag::BagWriterConfig config;
  config.directory = path;
  bag::BagWriter writer(config);
  writer.AddTopic({"/imu", "sensor_msgs/msg/Imu", "cdr", ""});
  writer.AddTopic({"/svr/drive/cmd", "svr_msgs/msg/DriveCommand", "cdr", ""});
  writer.AddTopic({"/points", "sensor_msgs/msg/PointCloud2", "cdr", ""});
  for (int i = 0; i < kImuCount; ++i) {
    if (i % 20 == 0) {
      sensor_msgs::msg::PointCloud2 cloud;
      cloud.header().stamp(msgs::ToTimeMsg(kStart + i * 5'000'000LL));
      cloud.header().frame_id("lidar");
      cloud.height(1);
      cloud.width(kCloudPoints);
      cloud.point_step(16);
      cloud.row_step(16 * kCloudPoints);
      cloud.data(std::vector<std::uint8_t>(16 * kCloudPoints, static_cast<std::uint8_t>(i / 20 + 1)));
      writer.Write("/points", kStart + i * 5'000'000LL, dds::EncodeCdr<sensor_msgs::msg::PointCloud2PubSubType>(cloud));
    }
    sensor_msgs::msg::Imu imu;
    imu.header().stamp(msgs::ToTimeMsg(kStart + i * 5'000'000LL));
    imu.header().frame_id("imu_link");
    imu.angular_velocity().z(0.01 * i);
    writer.Write("/imu", kStart + i * 5'000'000LL, dds::EncodeCdr<sensor_msgs::msg::ImuPubSubType>(imu));
    if (i % 10 == 0) {
      svr_msgs::msg::DriveCommand command;
      command.header().stamp(msgs::ToTimeMsg(kStart + i * 5'000'000LL));
      writer.Write("/svr/drive/cmd", kStart + i * 5'000'000LL,
                   dds::EncodeCdr<svr_msgs::msg::DriveCommandPubSubType>(command));
    }
  }
  writer.Close();
  return path;
}

TEST(GatewayReplaySource, PlaysARobotBagAsTheRobotWithItsClock) {
  UsePrivateDomain();
  const std::string bag = WriteRobotBag();
  dds::NodeOptions observer_options;
  observer_options.name = "observer";
  observer_options.heartbeat_period = std::chrono::milliseconds(0);
  dds::Node observer(observer_options);
  std::mutex mutex;
  std::vector<sensor_msgs::msg::Imu> imus;
  std::int64_t last_clock = 0;
  std::atomic<int> commands_seen{0};
  auto imu_sub = observer.CreateSubscription<sensor_msgs::msg::Imu>(
      dds::topics::kRealImu, dds::TopicQos::Sensor(500),
      [&](const sensor_msgs::msg::Imu& imu, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        imus.push_back(imu);
      });
  std::vector<sensor_msgs::msg::PointCloud2> clouds;
  auto cloud_sub = observer.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      dds::topics::kRealLidar, dds::TopicQos::Sensor(10),
      [&](const sensor_msgs::msg::PointCloud2& cloud, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        clouds.push_back(cloud);
      });
  auto clock_sub = observer.CreateSubscription<rosgraph_msgs::msg::Clock>(
      dds::topics::kClock, dds::TopicQos::Sensor(),
      [&](const rosgraph_msgs::msg::Clock& clock, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        last_clock = std::max(last_clock, msgs::ToNanoseconds(clock.clock()));
      });
  auto command_sub = observer.CreateSubscription<svr_msgs::msg::DriveCommand>(
      dds::topics::kDriveCommand, dds::QosOf(dds::topics::kDriveCommand),
      [&](const svr_msgs::msg::DriveCommand&, const dds::MessageInfo&) { commands_seen.fetch_add(1); });

  gateway::GatewayConfig config;
  config.source = gateway::SourceKind::kReplay;
  config.replay.bag = bag;
  dds::NodeOptions gateway_options;
  gateway_options.name = "svr_sensor_gateway";
  dds::Node gateway_node(gateway_options);
  gateway::GatewayNode gateway(gateway_node, config);
  // /svr/real/imu is best effort (its QoS class); a deep reader on one host loses next to
  // nothing at 200 Hz. Start once matched.
  ASSERT_TRUE(WaitUntil([&] { return imu_sub->MatchedWriters() > 0 && cloud_sub->MatchedWriters() > 0; }));
  // The writer learns of the reader a moment after the reader of the writer: best-effort
  // samples written in between would go nowhere.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::atomic<bool> stop{false};
  std::thread runner([&] { gateway.Run(stop); });
  EXPECT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return static_cast<int>(imus.size()) >= kImuCount - 2;
  }));
  stop = true;
  runner.join();

  std::lock_guard<std::mutex> lock(mutex);
  std::string missing;
  for (int i = 0, next = 0; i < kImuCount; ++i) {
    if (next < static_cast<int>(imus.size()) &&
        msgs::ToNanoseconds(imus[next].header().stamp()) == kStart + i * 5'000'000LL) {
      ++next;
    } else {
      missing += " " + std::to_string(i);
    }
  }
  ASSERT_GE(static_cast<int>(imus.size()), kImuCount - 2)
      << "best effort: at most a couple lost on one host; missing:" << missing;
  for (std::size_t i = 1; i < imus.size(); ++i) {
    EXPECT_LT(msgs::ToNanoseconds(imus[i - 1].header().stamp()), msgs::ToNanoseconds(imus[i].header().stamp()));
  }
  const sensor_msgs::msg::Imu& last = imus.back();
  const std::int64_t index = (msgs::ToNanoseconds(last.header().stamp()) - kStart) / 5'000'000LL;
  EXPECT_DOUBLE_EQ(last.angular_velocity().z(), 0.01 * static_cast<double>(index));
  EXPECT_EQ(last.header().frame_id(), "imu_link");
  EXPECT_GE(last_clock, kStart + (kImuCount - 10) * 5'000'000LL) << "/clock follows the bag's time";
  EXPECT_EQ(commands_seen.load(), 0) << "the bag's drive commands are another run's: not replayed";
  // The clouds, published from their own thread and participant: intact and in order.
  ASSERT_GE(static_cast<int>(clouds.size()), kCloudCount - 1) << "best effort: at most one lost on one host";
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    const std::int64_t index = (msgs::ToNanoseconds(clouds[i].header().stamp()) - kStart) / 100'000'000LL;
    EXPECT_EQ(clouds[i].width(), kCloudPoints);
    EXPECT_EQ(clouds[i].header().frame_id(), "lidar");
    ASSERT_EQ(clouds[i].data().size(), 16U * kCloudPoints);
    EXPECT_EQ(clouds[i].data().front(), index + 1);
    EXPECT_EQ(clouds[i].data().back(), index + 1);
    if (i > 0) {
      EXPECT_LT(msgs::ToNanoseconds(clouds[i - 1].header().stamp()), msgs::ToNanoseconds(clouds[i].header().stamp()));
    }
  }
  std::filesystem::remove_all(bag);
}

TEST(GatewayReplaySource, ABagWithoutRobotTopicsIsAClearError) {
  UsePrivateDomain();
  const std::string path = ::testing::TempDir() + "/svr_replay_empty_" + std::to_string(::getpid());
  std::filesystem::remove_all(path);
  {
    bag::BagWriterConfig config;
    config.directory = path;
    bag::BagWriter writer(config);
    writer.AddTopic({"/svr/drive/cmd", "svr_msgs/msg/DriveCommand", "cdr", ""});
    writer.Close();
  }
  gateway::GatewayConfig config;
  config.source = gateway::SourceKind::kReplay;
  config.replay.bag = path;
  dds::NodeOptions options;
  options.name = "svr_sensor_gateway";
  dds::Node node(options);
  try {
    gateway::GatewayNode gateway(node, config);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("no robot sensor topic"), std::string::npos) << error.what();
  }
  std::filesystem::remove_all(path);
}

}  // namespace
}  // namespace svr::testing
