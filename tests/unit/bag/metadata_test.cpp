// metadata.yaml as rosbag2 reads it (WriteMetadata), field by field, from a BagInfo made by
// hand; and what a folder that cannot take it gives.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "bag_test_util.h"
#include "svr/bag/bag_reader.h"
#include "svr/bag/bag_writer.h"

namespace svr::bag {
namespace {

namespace fs = std::filesystem;

BagInfo TwoTopicsTwoFiles() {
  BagInfo info;
  info.starting_time_ns = 1'700'000'000'123'456'789;
  info.duration_ns = 2'500'000'000;
  info.message_count = 7;
  info.topics.push_back({{"/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", OfferedQosYaml(true, false)}, 5});
  info.topics.push_back({{"/tf_static", "tf2_msgs/msg/TFMessage", "cdr", OfferedQosYaml(true, true)}, 2});
  info.files.push_back({"run_0.db3", info.starting_time_ns, 1'000'000'000, 4});
  info.files.push_back({"run_1.db3", info.starting_time_ns + 1'500'000'000, 1'000'000'000, 3});
  return info;
}

TEST(WriteMetadata, WritesRosbag2Version5FieldsAsGiven) {
  test::ScratchDir scratch("metadata_fields");
  const std::string dir = scratch.Path("bag");
  fs::create_directories(dir);
  const BagInfo info = TwoTopicsTwoFiles();
  WriteMetadata(dir, info);
  const YAML::Node root = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(root.IsMap());
  EXPECT_EQ(root["version"].as<int>(), 5);
  EXPECT_EQ(root["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(root["duration"]["nanoseconds"].as<std::int64_t>(), 2'500'000'000);
  EXPECT_EQ(root["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), 1'700'000'000'123'456'789);
  EXPECT_EQ(root["message_count"].as<std::uint64_t>(), 7U);
  ASSERT_EQ(root["topics_with_message_count"].size(), 2U);
  const YAML::Node imu = root["topics_with_message_count"][0];
  EXPECT_EQ(imu["topic_metadata"]["name"].as<std::string>(), "/svr/real/imu");
  EXPECT_EQ(imu["topic_metadata"]["type"].as<std::string>(), "sensor_msgs/msg/Imu");
  EXPECT_EQ(imu["topic_metadata"]["serialization_format"].as<std::string>(), "cdr");
  EXPECT_EQ(imu["message_count"].as<std::uint64_t>(), 5U);
  // The QoS text is itself YAML (rosbag2 parses it again): reliable = 1, volatile = 2.
  const YAML::Node imu_qos = YAML::Load(imu["topic_metadata"]["offered_qos_profiles"].as<std::string>());
  ASSERT_TRUE(imu_qos.IsSequence());
  EXPECT_EQ(imu_qos[0]["reliability"].as<int>(), 1);
  EXPECT_EQ(imu_qos[0]["durability"].as<int>(), 2);
  const YAML::Node tf_qos =
      YAML::Load(root["topics_with_message_count"][1]["topic_metadata"]["offered_qos_profiles"].as<std::string>());
  EXPECT_EQ(tf_qos[0]["durability"].as<int>(), 1);  // transient local
  EXPECT_EQ(root["relative_file_paths"].size(), 2U);
  EXPECT_EQ(root["relative_file_paths"][1].as<std::string>(), "run_1.db3");
  ASSERT_EQ(root["files"].size(), 2U);
  EXPECT_EQ(root["files"][1]["path"].as<std::string>(), "run_1.db3");
  EXPECT_EQ(root["files"][1]["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), 1'700'000'001'623'456'789);
  EXPECT_EQ(root["files"][1]["duration"]["nanoseconds"].as<std::int64_t>(), 1'000'000'000);
  EXPECT_EQ(root["files"][1]["message_count"].as<std::uint64_t>(), 3U);
  EXPECT_EQ(root["compression_format"].as<std::string>(), "");
}

TEST(WriteMetadata, ReplacesTheFileWholeAndLeavesNoTemporary) {
  test::ScratchDir scratch("metadata_replace");
  const std::string dir = scratch.Path("bag");
  fs::create_directories(dir);
  BagInfo info = TwoTopicsTwoFiles();
  WriteMetadata(dir, info);
  info.message_count = 9;
  WriteMetadata(dir, info);
  EXPECT_EQ(YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"]["message_count"].as<int>(), 9);
  EXPECT_FALSE(fs::exists(dir + "/metadata.yaml.tmp"));
}

TEST(WriteMetadata, AMissingFolderIsNamed) {
  EXPECT_THAT([] { WriteMetadata("/nonexistent/bag", TwoTopicsTwoFiles()); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("/nonexistent/bag/metadata.yaml.tmp")));
}

TEST(OfferedQosYaml, MapsReliabilityAndDurabilityToRmwEnums) {
  const YAML::Node best_effort = YAML::Load(OfferedQosYaml(false, false));
  EXPECT_EQ(best_effort[0]["reliability"].as<int>(), 2);
  EXPECT_EQ(best_effort[0]["durability"].as<int>(), 2);
  EXPECT_EQ(best_effort[0]["history"].as<int>(), 1);
  EXPECT_EQ(best_effort[0]["deadline"]["sec"].as<std::int64_t>(), 2147483647);
}

}  // namespace
}  // namespace svr::bag
