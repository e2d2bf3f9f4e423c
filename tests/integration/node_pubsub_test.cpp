// In-process integration tests of the node wrapper: two participants on a private domain.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/msgs/image.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/dds/error.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr_msgs/msg/Heartbeat.h"
#include "test_domain.h"

namespace svr::dds {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
using svr::testing::WaitUntil;

class NodePubSubTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { svr::testing::UsePrivateDomain(); }

  static NodeOptions Options(const std::string& name) {
    NodeOptions options;
    options.name = name;
    options.heartbeat_period = 0ms;
    return options;
  }

  static sensor_msgs::msg::Imu MakeImu(int index) {
    sensor_msgs::msg::Imu imu;
    imu.header().frame_id("imu_link");
    imu.header().stamp().sec(index);
    imu.angular_velocity().z(0.01 * index);
    imu.linear_acceleration().z(9.81);
    return imu;
  }
};

TEST_F(NodePubSubTest, DeliversTypedMessagesInOrder) {
  Node writer_node(Options("writer"));
  Node reader_node(Options("reader"));
  std::mutex mutex;
  std::vector<sensor_msgs::msg::Imu> received;
  // Keep-last must hold all 20: a shallower reliable history may replace unacknowledged
  // samples when the writer outruns the reader, which is the QoS working, not a loss.
  const TopicQos qos = TopicQos::State().WithDepth(32);
  auto subscription = reader_node.CreateSubscription<sensor_msgs::msg::Imu>(
      "/test/imu", qos, [&](const sensor_msgs::msg::Imu& imu, const MessageInfo& info) {
        EXPECT_GT(info.source_timestamp_ns, 0);
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(imu);
      });
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/imu", qos);
  ASSERT_TRUE(WaitUntil([&] { return publisher->MatchedReaders() == 1; }));
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(publisher->Publish(MakeImu(i)));
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size() == 20;
  }));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(received[static_cast<std::size_t>(i)], MakeImu(i));
  EXPECT_EQ(subscription->received(), 20U);
  EXPECT_EQ(writer_node.GetCounter("/test/imu published").load(), 20U);
}

// ROS 2 naming: a reader that knows nothing but the ROS 2 DDS names ("rt/...",
// "sensor_msgs::msg::dds_::Imu_") — as a ROS 2 node does — matches our writer, and the
// bytes it gets are the CDR our generated type decodes.
TEST_F(NodePubSubTest, ReaderKnowingOnlyRos2NamesInteroperates) {
  Node writer_node(Options("writer"));
  Node reader_node(Options("ros2_like_reader"));
  std::mutex mutex;
  std::vector<RawMessage> received;
  auto subscription = reader_node.CreateRawSubscription(
      "/test/ros2_named", "sensor_msgs::msg::dds_::Imu_", TopicQos::State(),
      [&](const RawMessage& message, const MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(message);
      });
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/ros2_named", TopicQos::State());
  ASSERT_TRUE(WaitUntil([&] { return publisher->MatchedReaders() == 1; }));
  ASSERT_TRUE(publisher->Publish(MakeImu(7)));
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return received.size() == 1;
  }));
  sensor_msgs::msg::ImuPubSubType typed;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(received[0].bytes.size()));
  std::copy(received[0].bytes.begin(), received[0].bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(received[0].bytes.size());
  sensor_msgs::msg::Imu decoded;
  ASSERT_TRUE(typed.deserialize(&payload, &decoded));
  EXPECT_EQ(decoded, MakeImu(7));

  // Both sides discovered each other under the ROS 2 names.
  bool saw_writer = false;
  for (const auto& endpoint : reader_node.Graph().endpoints) {
    if (endpoint.is_writer && endpoint.dds_topic == "rt/test/ros2_named") {
      saw_writer = true;
      EXPECT_EQ(endpoint.dds_type, "sensor_msgs::msg::dds_::Imu_");
    }
  }
  EXPECT_TRUE(saw_writer);
}

// The fastddsgen 2.3 defect: type objects registered under "sensor_msgs::msg::Imu" only.
// With the registry's fix our writers announce type information for the ROS 2 name. They
// announce no type object: building one crashes Fast DDS 2.9 participants that lack our
// types (discovery_server_test.cpp).
TEST_F(NodePubSubTest, WritersAnnounceTypeInformationButNoTypeObject) {
  Node writer_node(Options("writer"));
  Node observer(Options("observer"));
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/typed", TopicQos::Sensor());
  const DiscoveredEndpoint* found = nullptr;
  GraphSnapshot graph;
  ASSERT_TRUE(WaitUntil([&] {
    graph = observer.Graph();
    for (const auto& endpoint : graph.endpoints) {
      if (endpoint.is_writer && endpoint.dds_topic == "rt/test/typed") found = &endpoint;
    }
    return found != nullptr;
  }));
  EXPECT_TRUE(found->has_type_information);
  EXPECT_FALSE(found->has_type_object);
  EXPECT_EQ(graph.ParticipantName(found->participant), "writer");
}

TEST_F(NodePubSubTest, CallbackErrorsAreCountedDropsNotCrashes) {
  Node writer_node(Options("writer"));
  Node reader_node(Options("reader"));
  std::atomic<int> accepted{0};
  auto subscription = reader_node.CreateSubscription<sensor_msgs::msg::Imu>(
      "/test/validated", TopicQos::State(), [&](const sensor_msgs::msg::Imu& imu, const MessageInfo&) {
        if (imu.header().frame_id().empty()) throw std::runtime_error("Imu: empty frame_id");
        ++accepted;
      });
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/validated", TopicQos::State());
  ASSERT_TRUE(WaitUntil([&] { return publisher->MatchedReaders() == 1; }));
  sensor_msgs::msg::Imu bad = MakeImu(1);
  bad.header().frame_id("");
  for (int i = 0; i < 5; ++i) {
    publisher->Publish(MakeImu(i));
    publisher->Publish(bad);
  }
  ASSERT_TRUE(WaitUntil([&] { return subscription->received() == 10; }));
  EXPECT_EQ(accepted.load(), 5);
  EXPECT_EQ(subscription->dropped_invalid(), 5U);
  EXPECT_EQ(reader_node.GetCounter("/test/validated dropped_invalid").load(), 5U);
}

// The Done-when of the foundation: a malformed PointCloud2 or Image is rejected with a
// counted, logged error; the well-formed ones around it still get through.
TEST_F(NodePubSubTest, MalformedCloudsAndImagesAreCountedDrops) {
  Node writer_node(Options("writer"));
  Node reader_node(Options("reader"));
  std::atomic<int> clouds{0};
  std::atomic<int> images{0};
  auto cloud_reader = reader_node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      "/test/cloud", TopicQos::State(), [&](const sensor_msgs::msg::PointCloud2& cloud, const MessageInfo&) {
        clouds += static_cast<int>(svr::msgs::FromPointCloud2(cloud).points.size());
      });
  auto image_reader = reader_node.CreateSubscription<sensor_msgs::msg::Image>(
      "/test/image", TopicQos::State(), [&](const sensor_msgs::msg::Image& image, const MessageInfo&) {
        images += svr::msgs::ToCvMat(image).rows;
      });
  auto cloud_writer = writer_node.CreatePublisher<sensor_msgs::msg::PointCloud2>("/test/cloud", TopicQos::State());
  auto image_writer = writer_node.CreatePublisher<sensor_msgs::msg::Image>("/test/image", TopicQos::State());
  ASSERT_TRUE(WaitUntil([&] { return cloud_writer->MatchedReaders() == 1 && image_writer->MatchedReaders() == 1; }));

  std_msgs::msg::Header header;
  header.frame_id("sensor");
  svr::msgs::LidarPoint point;
  point.position = Eigen::Vector3f(1, 2, 3);
  sensor_msgs::msg::PointCloud2 good_cloud = svr::msgs::ToPointCloud2({point, point}, header);
  sensor_msgs::msg::PointCloud2 truncated_cloud = good_cloud;
  truncated_cloud.data().resize(10);
  sensor_msgs::msg::Image good_image = svr::msgs::ToImageMsg(cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)), "bgr8", header);
  sensor_msgs::msg::Image unknown_encoding = good_image;
  unknown_encoding.encoding("yuv_nonsense");

  cloud_writer->Publish(good_cloud);
  cloud_writer->Publish(truncated_cloud);
  cloud_writer->Publish(good_cloud);
  image_writer->Publish(unknown_encoding);
  image_writer->Publish(good_image);
  ASSERT_TRUE(WaitUntil([&] { return cloud_reader->received() == 3 && image_reader->received() == 2; }));
  EXPECT_EQ(clouds.load(), 4);  // two good clouds of two points
  EXPECT_EQ(images.load(), 4);  // one good image of four rows
  EXPECT_EQ(cloud_reader->dropped_invalid(), 1U);
  EXPECT_EQ(image_reader->dropped_invalid(), 1U);
}

TEST_F(NodePubSubTest, StaticTopicsReachLateJoiners) {
  Node writer_node(Options("writer"));
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/latched", TopicQos::Static());
  ASSERT_TRUE(publisher->Publish(MakeImu(42)));
  Node late(Options("late_joiner"));
  std::atomic<int> got{-1};
  auto subscription = late.CreateSubscription<sensor_msgs::msg::Imu>(
      "/test/latched", TopicQos::Static(),
      [&](const sensor_msgs::msg::Imu& imu, const MessageInfo&) { got = imu.header().stamp().sec(); });
  ASSERT_TRUE(WaitUntil([&] { return got.load() == 42; }));
}

TEST_F(NodePubSubTest, MissedDeadlineIsDetected) {
  Node writer_node(Options("writer"));
  Node reader_node(Options("reader"));
  auto subscription = reader_node.CreateSubscription<sensor_msgs::msg::Imu>(
      "/test/commands", TopicQos::State(50ms), [](const sensor_msgs::msg::Imu&, const MessageInfo&) {});
  auto publisher = writer_node.CreatePublisher<sensor_msgs::msg::Imu>("/test/commands", TopicQos::State(50ms));
  ASSERT_TRUE(WaitUntil([&] { return publisher->MatchedReaders() == 1; }));
  publisher->Publish(MakeImu(1));
  // No further samples: the reader must notice the stream stopped.
  ASSERT_TRUE(WaitUntil([&] { return subscription->deadline_missed() >= 2; }));
}

TEST_F(NodePubSubTest, HeartbeatCarriesNameHealthAndCounters) {
  NodeOptions options = Options("beating");
  options.heartbeat_period = 50ms;
  Node node(options);
  node.GetCounter("frames dropped_malformed") += 3;
  node.SetHealth(Health::kWarn, "camera late");
  Node monitor(Options("monitor"));
  std::mutex mutex;
  std::optional<svr_msgs::msg::Heartbeat> last;
  auto subscription = monitor.CreateSubscription<svr_msgs::msg::Heartbeat>(
      "/svr/heartbeat", TopicQos::State(), [&](const svr_msgs::msg::Heartbeat& beat, const MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        last = beat;
      });
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return last && last->sequence_number() >= 2 && last->state() == static_cast<std::uint8_t>(Health::kWarn);
  }));
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(last->node(), "beating");
  EXPECT_EQ(last->message(), "camera late");
  bool found = false;
  for (const auto& counter : last->counters()) {
    if (counter.name() == "frames dropped_malformed") found = counter.value() == 3;
  }
  EXPECT_TRUE(found);
}

TEST_F(NodePubSubTest, SimTimeFollowsClockTopic) {
  NodeOptions options = Options("sim_follower");
  options.use_sim_time = true;
  Node follower(options);
  EXPECT_EQ(follower.Now(), 0);
  Node clock_node(Options("clock"));
  auto clock = clock_node.CreatePublisher<rosgraph_msgs::msg::Clock>("/clock", TopicQos::Sensor(1));
  ASSERT_TRUE(WaitUntil([&] { return clock->MatchedReaders() == 1; }));
  rosgraph_msgs::msg::Clock tick;
  tick.clock().sec(100);
  tick.clock().nanosec(250);
  ASSERT_TRUE(WaitUntil([&] {
    clock->Publish(tick);
    return follower.Now() == 100'000'000'250LL;
  }));
}

// One participant holds one type support per type name: a raw reader of a type this process
// also writes typed (the recorder recording its own heartbeat) receives the same bytes.
TEST_F(NodePubSubTest, RawAndTypedEndpointsOfOneTypeShareAProcess) {
  Node node(Options("mixed"));
  auto typed_writer = node.CreatePublisher<sensor_msgs::msg::Imu>("/test/mixed", TopicQos::State());
  std::mutex mutex;
  std::vector<RawMessage> raw;
  auto raw_reader = node.CreateRawSubscription("/test/mixed", "sensor_msgs::msg::dds_::Imu_", TopicQos::State(),
                                               [&](const RawMessage& message, const MessageInfo&) {
                                                 std::lock_guard<std::mutex> lock(mutex);
                                                 raw.push_back(message);
                                               });
  ASSERT_TRUE(WaitUntil([&] { return typed_writer->MatchedReaders() == 1; }));
  ASSERT_TRUE(typed_writer->Publish(MakeImu(3)));
  ASSERT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return raw.size() == 1;
  }));
  sensor_msgs::msg::ImuPubSubType typed;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(raw[0].bytes.size()));
  std::copy(raw[0].bytes.begin(), raw[0].bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(raw[0].bytes.size());
  sensor_msgs::msg::Imu decoded;
  ASSERT_TRUE(typed.deserialize(&payload, &decoded));
  EXPECT_EQ(decoded, MakeImu(3));

  // Raw bytes written through the typed support reach a typed reader in another process.
  Node other(Options("other"));
  std::atomic<int> got{-1};
  auto typed_reader = other.CreateSubscription<sensor_msgs::msg::Imu>(
      "/test/mixed", TopicQos::State(), [&](const sensor_msgs::msg::Imu& imu, const MessageInfo&) { got = imu.header().stamp().sec(); });
  auto raw_writer = node.CreateRawPublisher("/test/mixed", "sensor_msgs::msg::dds_::Imu_", TopicQos::State());
  ASSERT_TRUE(WaitUntil([&] { return raw_writer->MatchedReaders() >= 1; }));
  ASSERT_TRUE(WaitUntil([&] {
    raw_writer->Publish(raw[0]);
    return got.load() == 3;
  }));
}

TEST_F(NodePubSubTest, TypedEndpointsAfterRawOnesOfTheSameTypeAreRefusedClearly) {
  Node node(Options("raw_first"));
  auto raw_reader = node.CreateRawSubscription("/test/raw_first", "sensor_msgs::msg::dds_::Imu_", TopicQos::Sensor(),
                                               [](const RawMessage&, const MessageInfo&) {});
  try {
    node.CreatePublisher<sensor_msgs::msg::Imu>("/test/raw_first_typed", TopicQos::Sensor());
    ADD_FAILURE() << "accepted a typed writer after a raw reader of the same type";
  } catch (const DdsError& error) {
    EXPECT_THAT(error.what(), HasSubstr("already read or written as raw bytes in this process"));
  }
}

TEST_F(NodePubSubTest, RejectsBadNamesAndTypesClearly) {
  Node node(Options("validator"));
  try {
    node.CreatePublisher<sensor_msgs::msg::Imu>("relative/imu", TopicQos::Sensor());
    ADD_FAILURE() << "accepted a relative topic name";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("must be absolute"));
  }
  try {
    node.CreatePublisher<int>("/test/int", TopicQos::Sensor());
    ADD_FAILURE() << "accepted a non-IDL type";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("is not an IDL type of this build"));
  }
  auto imu = node.CreatePublisher<sensor_msgs::msg::Imu>("/test/one_type", TopicQos::Sensor());
  try {
    node.CreateRawPublisher("/test/one_type", "sensor_msgs::msg::dds_::Image_", TopicQos::Sensor());
    ADD_FAILURE() << "accepted a second type on one topic";
  } catch (const std::exception& error) {
    EXPECT_THAT(error.what(), HasSubstr("already has type sensor_msgs::msg::dds_::Imu_"));
  }
  EXPECT_THROW(Node(NodeOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace svr::dds
