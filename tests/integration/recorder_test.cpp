// The recorder as a user runs it: svr_recorder records the demo streams of another process,
// including topics that appear after it started, and stops cleanly on SIGTERM with a bag
// whose every Imu decodes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <map>
#include <regex>
#include <thread>

#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "svr/bag/bag_reader.h"
#include "test_domain.h"
#include "test_process.h"

namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

const std::string kBin = SVR_BINARY_DIR;
const std::string kRecorder = kBin + "/services/recorder/node/svr_recorder";
const std::string kDemo = kBin + "/tools/demo_sensors/svr_demo_sensors";
const std::string kSvr = kBin + "/tools/svr/svr";

std::string RunCommand(const std::string& command) { return svr::testing::RunCommand(command).output; }

TEST(Recorder, RecordsLateTopicsOfAnotherProcessAndClosesCleanly) {
  svr::testing::UsePrivateDomain();
  const std::string bag = ::testing::TempDir() + "/svr_recorder_test_bag";
  std::filesystem::remove_all(bag);
  svr::testing::ChildProcess recorder({kRecorder, "--all", "-o", bag});
  std::this_thread::sleep_for(500ms);  // the demo's topics appear after the recorder started
  svr::testing::ChildProcess demo({kDemo, "--duration", "60"});
  // Wait (event, not time) until the recorder has subscribed to the late topics, then let
  // 2 s of data flow: 400 Imu at 200 Hz.
  bool subscribed = false;
  for (int attempt = 0; attempt < 20 && !subscribed; ++attempt) {
    const std::string list = RunCommand(kSvr + " topic list --wait 1");
    subscribed = std::regex_search(list, std::regex(R"(/svr/demo/imu +sensor_msgs/msg/Imu +1 +1\n)")) &&
                 std::regex_search(list, std::regex(R"(/svr/demo/lidar/points +sensor_msgs/msg/PointCloud2 +1 +1\n)"));
  }
  EXPECT_TRUE(subscribed) << "the recorder never subscribed to the demo's topics";
  std::this_thread::sleep_for(2000ms);
  const int demo_exit = demo.StopWith(SIGTERM);
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(recorder.StopWith(SIGTERM), 0);
  EXPECT_EQ(demo_exit, 0);
  ASSERT_TRUE(std::filesystem::exists(bag + "/metadata.yaml"));

  svr::bag::BagReader reader(bag);
  const svr::bag::BagInfo info = reader.Info();
  std::map<std::string, std::pair<std::string, std::uint64_t>> topics;
  for (const auto& [topic, count] : info.topics) topics[topic.name] = {topic.type, count};
  ASSERT_EQ(topics.count("/svr/demo/imu"), 1U);
  EXPECT_EQ(topics["/svr/demo/imu"].first, "sensor_msgs/msg/Imu");
  EXPECT_EQ(topics["/svr/demo/lidar/points"].first, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(topics["/svr/heartbeat"].first, "svr_msgs/msg/Heartbeat");
  // At least the 2 s after subscription: 400 Imu at 200 Hz and 20 clouds at 10 Hz, with room
  // for a loaded machine's scheduling (best-effort streams; the demo itself may run late).
  EXPECT_GT(topics["/svr/demo/imu"].second, 300U);
  EXPECT_GT(topics["/svr/demo/lidar/points"].second, 14U);

  reader.SetTopicFilter({"/svr/demo/imu"});
  sensor_msgs::msg::ImuPubSubType type;
  std::uint64_t decoded = 0;
  std::int64_t previous_ns = 0;
  while (auto message = reader.ReadNext()) {
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(message->serialized.size()));
    std::copy(message->serialized.begin(), message->serialized.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(message->serialized.size());
    sensor_msgs::msg::Imu imu;
    ASSERT_TRUE(type.deserialize(&payload, &imu));
    EXPECT_EQ(imu.header().frame_id(), "imu_link");
    EXPECT_GE(message->receive_time_ns, previous_ns);
    previous_ns = message->receive_time_ns;
    ++decoded;
  }
  EXPECT_EQ(decoded, topics["/svr/demo/imu"].second);

  const std::string printed = RunCommand(kSvr + " bag info " + bag);
  EXPECT_THAT(printed, HasSubstr("/svr/demo/imu"));
  EXPECT_THAT(printed, HasSubstr("sensor_msgs/msg/Imu"));
}

TEST(Recorder, RefusesToOverwriteAnExistingBagAndNeedsASelection) {
  const std::string existing = ::testing::TempDir() + "svr_existing_bag";
  std::filesystem::create_directories(existing);
  EXPECT_THAT(RunCommand(kRecorder + " --all -o " + existing), HasSubstr("'" + existing + "' already exists"));
  EXPECT_THAT(RunCommand(kRecorder + " -o " + existing + "/new_bag"), HasSubstr("nothing selected"));
}

}  // namespace
