// The sensor gateway's ros2 source against a stand-in for a LIMO's ROS 2 drivers: the
// drivers' topics (ROS 2 names and types) come out under /svr/real/... carrying the same
// data, a LaserScan becomes a point cloud, and the arbitrated drive command goes out on
// /cmd_vel.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "gateway_node.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "test_domain.h"

namespace svr::testing {
namespace {

std::unique_ptr<dds::Node> MakeNode(const std::string& name) {
  dds::NodeOptions options;
  options.name = name;
  options.heartbeat_period = std::chrono::milliseconds(0);
  return std::make_unique<dds::Node>(options);
}

/// The latest sample of one topic.
template <class Msg>
struct Latest {
  std::mutex mutex;
  std::optional<Msg> value;
  std::unique_ptr<dds::Subscription> subscription;
  Latest(dds::Node& node, const std::string& topic, const dds::TopicQos& qos) {
    subscription = node.CreateSubscription<Msg>(topic, qos, [this](const Msg& msg, const dds::MessageInfo&) {
      std::lock_guard<std::mutex> lock(mutex);
      value = msg;
    });
  }
  std::optional<Msg> Get() {
    std::lock_guard<std::mutex> lock(mutex);
    return value;
  }
};

class Ros2SourceTest : public ::testing::Test {
 protected:
  void Start(const gateway::GatewayConfig& config) {
    UsePrivateDomain();
    gateway_dds_ = MakeNode("svr_sensor_gateway");
    gateway_ = std::make_unique<gateway::GatewayNode>(*gateway_dds_, config);
    thread_ = std::thread([this] { gateway_->Run(stop_); });
    driver_ = MakeNode("limo_drivers");
    consumer_ = MakeNode("svr_consumer");
  }
  void TearDown() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  /// Publishes @p message on @p topic every 20 ms until @p received, at most 10 s.
  template <class Msg, class Received>
  bool PublishUntil(const std::string& topic, const Msg& message, Received received) {
    auto publisher = driver_->CreatePublisher<Msg>(topic, dds::TopicQos::Sensor());
    return WaitUntil(
        [&] {
          publisher->Publish(message);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          return received();
        },
        std::chrono::seconds(10));
  }

  std::unique_ptr<dds::Node> gateway_dds_;
  std::unique_ptr<gateway::GatewayNode> gateway_;
  std::unique_ptr<dds::Node> driver_;
  std::unique_ptr<dds::Node> consumer_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

gateway::GatewayConfig Ros2Config() {
  gateway::GatewayConfig config;
  config.source = gateway::SourceKind::kRos2;
  config.arbitration.initial_mode = gateway::DriveMode::kManual;
  return config;  // LIMO topic names by default (svr/gateway/ros2_topic_map.h)
}

std_msgs::msg::Header Stamped(std::int64_t ns, const char* frame) {
  std_msgs::msg::Header header;
  header.stamp(msgs::ToTimeMsg(ns));
  header.frame_id(frame);
  return header;
}

TEST_F(Ros2SourceTest, RelaysTheDriversTopicsUnchangedUnderSvrNames) {
  Start(Ros2Config());
  Latest<sensor_msgs::msg::Imu> imu(*consumer_, dds::topics::kRealImu, dds::TopicQos::Sensor());
  Latest<sensor_msgs::msg::PointCloud2> cloud(*consumer_, dds::topics::kRealLidar, dds::TopicQos::Sensor());
  Latest<sensor_msgs::msg::Image> image(*consumer_, dds::topics::kRealCameraImage, dds::TopicQos::Sensor());
  Latest<sensor_msgs::msg::CameraInfo> info(*consumer_, dds::topics::kRealCameraInfo,
                                           dds::QosOf(dds::topics::kRealCameraInfo));
  Latest<nav_msgs::msg::Odometry> odom(*consumer_, dds::topics::kRealWheelOdom, dds::TopicQos::Sensor());

  sensor_msgs::msg::Imu imu_in;
  imu_in.header(Stamped(1'700'000'000'123'456'789, "imu_link"));
  imu_in.angular_velocity().z(0.25);
  imu_in.linear_acceleration().z(9.81);
  ASSERT_TRUE(PublishUntil("/imu", imu_in, [&] { return imu.Get().has_value(); }));
  EXPECT_EQ(*imu.Get(), imu_in);

  std::vector<LidarPoint> points(500);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].position = Eigen::Vector3f(1.0F + 0.01F * static_cast<float>(i), 0.5F, 0.1F);
    points[i].ring = static_cast<std::uint16_t>(i % 16);
    points[i].time_offset_s = 1e-4F * static_cast<float>(i);
  }
  const sensor_msgs::msg::PointCloud2 cloud_in = msgs::ToPointCloud2(points, Stamped(1'700'000'000'200'000'000, "laser"));
  ASSERT_TRUE(PublishUntil("/points", cloud_in, [&] { return cloud.Get().has_value(); }));
  EXPECT_EQ(*cloud.Get(), cloud_in);

  sensor_msgs::msg::Image image_in;
  image_in.header(Stamped(1'700'000'000'300'000'000, "camera_color_optical_frame"));
  image_in.width(4);
  image_in.height(2);
  image_in.encoding("rgb8");
  image_in.step(12);
  for (int i = 0; i < 24; ++i) image_in.data().push_back(static_cast<std::uint8_t>(10 * i));
  ASSERT_TRUE(PublishUntil("/camera/color/image_raw", image_in, [&] { return image.Get().has_value(); }));
  EXPECT_EQ(*image.Get(), image_in);

  sensor_msgs::msg::CameraInfo info_in;
  info_in.header(image_in.header());
  info_in.width(640);
  info_in.height(480);
  info_in.k({500, 0, 320, 0, 500, 240, 0, 0, 1});
  ASSERT_TRUE(PublishUntil("/camera/color/camera_info", info_in, [&] { return info.Get().has_value(); }));
  EXPECT_EQ(*info.Get(), info_in);

  nav_msgs::msg::Odometry odom_in;
  odom_in.header(Stamped(1'700'000'000'400'000'000, "odom"));
  odom_in.child_frame_id("base_link");
  odom_in.twist().twist().linear().x(0.4);
  ASSERT_TRUE(PublishUntil("/odom", odom_in, [&] { return odom.Get().has_value(); }));
  EXPECT_EQ(*odom.Get(), odom_in);
  EXPECT_GE(gateway_->Stats().relayed, 5U);
}

TEST_F(Ros2SourceTest, TurnsALaserScanIntoTheLidarCloud) {
  gateway::GatewayConfig config = Ros2Config();
  config.ros2.scan = "/scan";
  Start(config);
  Latest<sensor_msgs::msg::PointCloud2> cloud(*consumer_, dds::topics::kRealLidar, dds::TopicQos::Sensor());
  sensor_msgs::msg::LaserScan scan;
  scan.header(Stamped(1'700'000'000'500'000'000, "laser_link"));
  scan.angle_min(0.0F);
  scan.angle_increment(static_cast<float>(M_PI / 2));
  scan.angle_max(static_cast<float>(M_PI));
  scan.time_increment(1e-3F);
  scan.range_min(0.1F);
  scan.range_max(10.0F);
  scan.ranges({2.0F, 3.0F, std::numeric_limits<float>::infinity()});
  ASSERT_TRUE(PublishUntil("/scan", scan, [&] { return cloud.Get().has_value(); }));
  const msgs::LidarScan points = msgs::FromPointCloud2(*cloud.Get());
  ASSERT_EQ(points.points.size(), 2U);  // the third ray had no return
  EXPECT_NEAR(points.points[0].position.x(), 2.0F, 1e-5);
  EXPECT_NEAR(points.points[1].position.y(), 3.0F, 1e-5);
  EXPECT_EQ(cloud.Get()->header(), scan.header());
}

TEST_F(Ros2SourceTest, WritesTheArbitratedCommandAsCmdVelAndStopsWhenCommandsStop) {
  Start(Ros2Config());
  Latest<geometry_msgs::msg::Twist> cmd_vel(*consumer_, "/cmd_vel", dds::TopicQos::State());
  auto commands = consumer_->CreatePublisher<svr_msgs::msg::DriveCommand>(dds::topics::kDriveCommand,
                                                                          dds::QosOf(dds::topics::kDriveCommand));
  // A human at full throttle, turning left: the robot is told to speed up and turn left.
  const bool moving = WaitUntil(
      [&] {
        svr_msgs::msg::DriveCommand command;
        command.header().stamp(msgs::ToTimeMsg(SystemNowNs()));
        command.throttle(1.0F);
        command.steer(0.5F);
        command.source(svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
        commands->Publish(command);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        const auto twist = cmd_vel.Get();
        return twist && twist->linear().x() > 0.0;
      },
      std::chrono::seconds(10));
  ASSERT_TRUE(moving);
  EXPECT_GT(cmd_vel.Get()->angular().z(), 0.0);
  // No more commands: within the watchdog timeout the gateway commands a stop.
  EXPECT_TRUE(WaitUntil([&] { return cmd_vel.Get()->linear().x() == 0.0; }, std::chrono::seconds(5)));
  EXPECT_GE(gateway_->Stats().watchdog_trips, 1U);
}

}  // namespace
}  // namespace svr::testing
