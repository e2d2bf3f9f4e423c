// Record -> play -> record: a bag of Imu at 200 Hz, PointCloud2 at 20 Hz, Image at 30 Hz and
// our own DriveCommand is played by `svr bag play` into a recording svr_recorder, and every
// message comes back byte for byte, in order, per topic.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <random>

#include <opencv2/core.hpp>

#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/dds/type_registry.h"
#include "svr/msgs/image.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_reader.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "test_domain.h"
#include "test_process.h"

namespace {

using ::testing::HasSubstr;
namespace rec = svr::bag;

const std::string kBin = SVR_BINARY_DIR;

template <class Msg>
std::vector<std::uint8_t> Serialize(Msg& message) {
  const auto& registry = svr::dds::TypeRegistry::Instance();
  auto type = registry.MakeTypeSupport(*registry.FindByCppType(typeid(Msg)));
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type->getSerializedSizeProvider(&message)());
  EXPECT_TRUE(type->serialize(&message, &payload));
  std::vector<std::uint8_t> bytes(payload.data, payload.data + payload.length);
  // RTPS carries serialized payloads padded with zeros to a multiple of 4 bytes, so a bag
  // recorded from the wire holds them padded; the source bag here is built the same way.
  bytes.resize((bytes.size() + 3) / 4 * 4, 0);
  return bytes;
}

using TopicMessages = std::map<std::string, std::vector<std::vector<std::uint8_t>>>;

/// Writes 2 s of the mixed set into @p directory and returns what it wrote, per topic.
TopicMessages WriteMixedBag(const std::string& directory) {
  rec::BagWriterConfig config;
  config.directory = directory;
  rec::BagWriter writer(config);
  writer.AddTopic({"/rt/imu", "sensor_msgs/msg/Imu", "cdr", ""});
  writer.AddTopic({"/rt/points", "sensor_msgs/msg/PointCloud2", "cdr", ""});
  writer.AddTopic({"/rt/image", "sensor_msgs/msg/Image", "cdr", ""});
  writer.AddTopic({"/rt/drive", "svr_msgs/msg/DriveCommand", "cdr", ""});
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-5, 5);
  TopicMessages written;
  const std::int64_t t0 = 1'700'000'000'000'000'000LL;
  struct Item {
    std::int64_t t;
    std::string topic;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Item> items;
  for (int i = 0; i < 400; ++i) {  // 200 Hz
    sensor_msgs::msg::Imu imu;
    imu.header().stamp(svr::msgs::ToTimeMsg(t0 + i * 5'000'000LL));
    imu.header().frame_id("imu_link");
    imu.angular_velocity().z(0.001 * i);
    imu.linear_acceleration().z(9.81);
    items.push_back({t0 + i * 5'000'000LL, "/rt/imu", Serialize(imu)});
  }
  for (int i = 0; i < 40; ++i) {  // 20 Hz, 4000 points
    std::vector<svr::msgs::LidarPoint> points(4000);
    for (auto& p : points) p.position = Eigen::Vector3f(coordinate(random), coordinate(random), coordinate(random));
    std_msgs::msg::Header header;
    header.frame_id("lidar");
    header.stamp(svr::msgs::ToTimeMsg(t0 + i * 50'000'000LL));
    sensor_msgs::msg::PointCloud2 cloud = svr::msgs::ToPointCloud2(points, header);
    items.push_back({t0 + i * 50'000'000LL + 1, "/rt/points", Serialize(cloud)});
  }
  for (int i = 0; i < 60; ++i) {  // 30 Hz, 160 x 120 rgb8
    cv::Mat rgb(120, 160, CV_8UC3);
    cv::randu(rgb, cv::Scalar::all(0), cv::Scalar::all(255));
    std_msgs::msg::Header header;
    header.frame_id("camera");
    sensor_msgs::msg::Image image = svr::msgs::ToImageMsg(rgb, "rgb8", header);
    items.push_back({t0 + i * 33'333'333LL + 2, "/rt/image", Serialize(image)});
  }
  for (int i = 0; i < 100; ++i) {  // 50 Hz
    svr_msgs::msg::DriveCommand command;
    command.steer(0.01F * static_cast<float>(i));
    command.throttle(0.5F);
    command.source(2);
    items.push_back({t0 + i * 20'000'000LL + 3, "/rt/drive", Serialize(command)});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  for (auto& item : items) {
    written[item.topic].push_back(item.bytes);
    EXPECT_TRUE(writer.Write(item.topic, item.t, std::move(item.bytes)));
  }
  writer.Close();
  return written;
}

TEST(BagRoundTrip, PlayedMessagesAreRecordedByteForByteInOrder) {
  svr::testing::UsePrivateDomain();
  const std::string source = ::testing::TempDir() + "svr_round_trip_source";
  const std::string copy = ::testing::TempDir() + "svr_round_trip_copy";
  std::filesystem::remove_all(source);
  std::filesystem::remove_all(copy);
  const TopicMessages written = WriteMixedBag(source);

  TopicMessages recorded;
  {
    svr::testing::ChildProcess recorder(
        {kBin + "/services/recorder/node/svr_recorder", "--regex", "^/rt/", "-o", copy});
    const svr::testing::CommandResult play =
        svr::testing::RunCommand(kBin + "/tools/svr/svr bag play " + source + " --wait-for-subscribers 20");
    ASSERT_EQ(play.exit_code, 0) << play.output;
    EXPECT_THAT(play.output, HasSubstr("played 600 messages (0 failed) with "));
    // Real-time priority by default: taken where the process may, else refused with a notice.
    EXPECT_THAT(play.output, ::testing::AnyOf(HasSubstr("with SCHED_FIFO 10,"), HasSubstr("real-time priority 10 refused")));
    ASSERT_EQ(recorder.StopWith(SIGTERM), 0);
  }
  rec::BagReader reader(copy);
  while (auto message = reader.ReadNext()) recorded[message->topic].push_back(message->serialized);
  for (const auto& [topic, messages] : written) {
    SCOPED_TRACE(topic);
    ASSERT_EQ(recorded[topic].size(), messages.size());
    for (std::size_t i = 0; i < messages.size(); ++i) {
      const auto& got = recorded[topic][i];
      const auto& want = messages[i];
      std::size_t at = 0;
      while (at < std::min(got.size(), want.size()) && got[at] == want[at]) ++at;
      ASSERT_TRUE(got == want) << "message " << i << " differs: sizes " << got.size() << " vs " << want.size()
                               << ", first difference at byte " << at;
    }
  }
  // The recorded types are the original ones, so ROS 2 tools see the same bag.
  std::map<std::string, std::string> types;
  for (const auto& [topic, count] : reader.Info().topics) types[topic.name] = topic.type;
  EXPECT_EQ(types["/rt/image"], "sensor_msgs/msg/Image");
  EXPECT_EQ(types["/rt/drive"], "svr_msgs/msg/DriveCommand");
}

TEST(BagRoundTrip, PlayWithoutRealTimePrivilegeSaysSoFirstAndPlaysEverything) {
  // As root, drop CAP_SYS_NICE from the player (root's RLIMIT_RTPRIO is 0 here, so SCHED_FIFO is
  // then refused); as another user without the privilege, play as it is.
  std::string prefix;
  if (::geteuid() == 0) {
    if (svr::testing::RunCommand("setpriv --bounding-set -sys_nice true").exit_code != 0) {
      GTEST_SKIP() << "setpriv cannot drop CAP_SYS_NICE here";
    }
    prefix = "setpriv --bounding-set -sys_nice ";
  } else if (svr::testing::RunCommand("chrt -f 10 true").exit_code == 0) {
    GTEST_SKIP() << "this user may use SCHED_FIFO: nothing is refused";
  }
  svr::testing::UsePrivateDomain();
  const std::string source = ::testing::TempDir() + "svr_unprivileged_play_source";
  std::filesystem::remove_all(source);
  WriteMixedBag(source);
  const svr::testing::CommandResult play = svr::testing::RunCommand(prefix + kBin + "/tools/svr/svr bag play " + source);
  ASSERT_EQ(play.exit_code, 0) << play.output;
  const std::size_t refused = play.output.find("real-time priority 10 refused");
  const std::size_t playing = play.output.find("playing " + source);
  ASSERT_NE(refused, std::string::npos) << play.output;
  EXPECT_LT(refused, playing) << "said before playing:\n" << play.output;
  EXPECT_THAT(play.output, HasSubstr("played 600 messages (0 failed) with the normal scheduler,"));
  std::filesystem::remove_all(source);
}

}  // namespace
