#include "svr/dds/topic_names.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace svr::dds {
namespace {

using ::testing::HasSubstr;

TEST(ToDdsTopicName, PrefixesRosTopicsWithRt) {
  EXPECT_EQ(ToDdsTopicName("/svr/real/imu"), "rt/svr/real/imu");
  EXPECT_EQ(ToDdsTopicName("/tf"), "rt/tf");
  EXPECT_EQ(ToDdsTopicName("/_private/x_1"), "rt/_private/x_1");
}

void ExpectRejected(const std::string& name, const std::string& why) {
  try {
    ToDdsTopicName(name);
    ADD_FAILURE() << "accepted '" << name << "'";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("'" + name + "'"));
    EXPECT_THAT(error.what(), HasSubstr(why));
  }
}

TEST(ToDdsTopicName, RejectsNamesRos2Rejects) {
  ExpectRejected("svr/imu", "absolute");
  ExpectRejected("", "absolute");
  ExpectRejected("/", "names no topic");
  ExpectRejected("/svr/", "end with '/'");
  ExpectRejected("/svr//imu", "empty segment");
  ExpectRejected("/svr/1imu", "segment starts with '1'");
  ExpectRejected("/svr/im-u", "character '-'");
  ExpectRejected("/svr/im u", "character ' '");
}

TEST(ToRosTopicName, InvertsToDdsTopicNameAndIgnoresNonTopics) {
  EXPECT_EQ(ToRosTopicName(ToDdsTopicName("/svr/real/camera/image")), "/svr/real/camera/image");
  EXPECT_EQ(ToRosTopicName("rq/add_two_intsRequest"), std::nullopt);
  EXPECT_EQ(ToRosTopicName("rt/"), std::nullopt);
  EXPECT_EQ(ToRosTopicName("plain_dds_topic"), std::nullopt);
}

TEST(RosTypeNames, MapBetweenRosAndDdsSpelling) {
  EXPECT_EQ(RosTypeNameFromDds("sensor_msgs::msg::dds_::Imu_"), "sensor_msgs/msg/Imu");
  EXPECT_EQ(DdsTypeNameFromRos("tf2_msgs/msg/TFMessage"), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(RosTypeNameFromDds("sensor_msgs::msg::Imu"), std::nullopt);  // the unmangled IDL name
  EXPECT_EQ(DdsTypeNameFromRos("sensor_msgs/Imu"), std::nullopt);
}

}  // namespace
}  // namespace svr::dds
