#include "svr/dds/cdr.h"

#include <gtest/gtest.h>

#include <string>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"

namespace svr::dds {
namespace {

nav_msgs::msg::Odometry SampleOdometry() {
  nav_msgs::msg::Odometry odom;
  odom.header().stamp().sec(7);
  odom.header().frame_id("virtual_world");
  odom.child_frame_id("base_link");
  odom.pose().pose().position().x(1.25);
  odom.pose().pose().orientation().w(1.0);
  odom.twist().twist().linear().x(0.5);
  return odom;
}

TEST(Cdr, DecodesWhatItEncodes) {
  const nav_msgs::msg::Odometry odom = SampleOdometry();
  const std::vector<std::uint8_t> bytes = EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom);
  ASSERT_GE(bytes.size(), 4U);
  EXPECT_EQ(bytes[1], 0x01);  // encapsulation: CDR little endian
  nav_msgs::msg::Odometry decoded;
  ASSERT_TRUE(DecodeCdr<nav_msgs::msg::OdometryPubSubType>(bytes, decoded));
  EXPECT_EQ(decoded, odom);
}

TEST(Cdr, DecodesASequenceOfStructs) {
  svr_msgs::msg::ObstacleArray array;
  array.obstacles().resize(2);
  array.obstacles()[1].id("cutter");
  array.obstacles()[1].pose().position().y(-0.5);
  svr_msgs::msg::ObstacleArray decoded;
  ASSERT_TRUE(DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(array),
                                                                 decoded));
  ASSERT_EQ(decoded.obstacles().size(), 2U);
  EXPECT_EQ(decoded.obstacles()[1].id(), "cutter");
  EXPECT_EQ(decoded.obstacles()[1].pose().position().y(), -0.5);
}

TEST(Cdr, AReusedBufferHoldsNothingOfTheMessageBefore) {
  // DecodeCdr keeps its buffer per thread: a long message, then a truncated copy of it (the
  // rest of the long one still in the buffer, past the new length), then a short one.
  svr_msgs::msg::ObstacleArray many;
  many.obstacles().resize(50);
  for (std::size_t i = 0; i < many.obstacles().size(); ++i) many.obstacles()[i].id("obstacle_" + std::to_string(i));
  std::vector<std::uint8_t> bytes = EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(many);
  svr_msgs::msg::ObstacleArray decoded;
  ASSERT_TRUE(DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(bytes, decoded));
  EXPECT_EQ(decoded, many);
  bytes.resize(bytes.size() - 40);
  EXPECT_FALSE(DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(bytes, decoded));
  svr_msgs::msg::ObstacleArray one;
  one.obstacles().resize(1);
  one.obstacles()[0].id("only");
  ASSERT_TRUE(DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(one),
                                                                 decoded));
  EXPECT_EQ(decoded, one);
}

TEST(Cdr, RefusesBytesThatDoNotDecode) {
  nav_msgs::msg::Odometry out;
  EXPECT_FALSE(DecodeCdr<nav_msgs::msg::OdometryPubSubType>({}, out));
  EXPECT_FALSE(DecodeCdr<nav_msgs::msg::OdometryPubSubType>({0x00, 0x01}, out));  // shorter than the header
  std::vector<std::uint8_t> bytes = EncodeCdr<nav_msgs::msg::OdometryPubSubType>(SampleOdometry());
  bytes.resize(bytes.size() / 2);  // truncated in the middle of the pose
  EXPECT_FALSE(DecodeCdr<nav_msgs::msg::OdometryPubSubType>(bytes, out));
  // An empty array whose sequence length (its last 4 bytes, little endian) claims 1000 obstacles.
  std::vector<std::uint8_t> absurd = EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(svr_msgs::msg::ObstacleArray());
  ASSERT_GE(absurd.size(), 8U);
  absurd[absurd.size() - 4] = 0xe8;
  absurd[absurd.size() - 3] = 0x03;
  svr_msgs::msg::ObstacleArray array;
  EXPECT_FALSE(DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(absurd, array));
}

}  // namespace
}  // namespace svr::dds
