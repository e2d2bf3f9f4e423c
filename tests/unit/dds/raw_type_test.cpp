#include "svr/dds/raw_type.h"

#include <gtest/gtest.h>

#include "sensor_msgs/msg/ImuPubSubTypes.h"

namespace svr::dds {
namespace {

namespace rtps = eprosima::fastrtps::rtps;

sensor_msgs::msg::Imu SampleImu() {
  sensor_msgs::msg::Imu imu;
  imu.header().frame_id("imu_link");
  imu.header().stamp().sec(12);
  imu.angular_velocity().z(0.25);
  imu.linear_acceleration_covariance()[8] = 3.5;
  return imu;
}

TEST(RawPubSubType, AnnouncesOnlyItsNameNoTypeInformation) {
  RawPubSubType raw("sensor_msgs::msg::dds_::Imu_");
  EXPECT_STREQ(raw.getName(), "sensor_msgs::msg::dds_::Imu_");
  EXPECT_FALSE(raw.auto_fill_type_object());
  EXPECT_FALSE(raw.auto_fill_type_information());
  EXPECT_FALSE(raw.m_isGetKeyDefined);
}

TEST(RawPubSubType, KeepsTheSerializedBytesIncludingEncapsulation) {
  sensor_msgs::msg::ImuPubSubType typed;
  sensor_msgs::msg::Imu imu = SampleImu();
  rtps::SerializedPayload_t payload(typed.getSerializedSizeProvider(&imu)());
  ASSERT_TRUE(typed.serialize(&imu, &payload));

  RawPubSubType raw("sensor_msgs::msg::dds_::Imu_");
  RawMessage message;
  ASSERT_TRUE(raw.deserialize(&payload, &message));
  ASSERT_EQ(message.bytes.size(), payload.length);
  // Byte 1 of the CDR encapsulation header is the representation: 0x01 = CDR little endian.
  EXPECT_EQ(message.bytes[0], 0x00);
  EXPECT_EQ(message.bytes[1], 0x01);

  // Writing the bytes back yields a payload the generated type decodes to the same message.
  rtps::SerializedPayload_t rewritten(raw.getSerializedSizeProvider(&message)());
  ASSERT_TRUE(raw.serialize(&message, &rewritten));
  EXPECT_EQ(rewritten.encapsulation, CDR_LE);
  sensor_msgs::msg::Imu decoded;
  ASSERT_TRUE(typed.deserialize(&rewritten, &decoded));
  EXPECT_EQ(decoded, imu);
}

TEST(RawPubSubType, RefusesToWriteFewerBytesThanAnEncapsulationHeader) {
  RawPubSubType raw("x::msg::dds_::Y_");
  RawMessage message;
  message.bytes = {0x00, 0x01};
  rtps::SerializedPayload_t payload(16);
  EXPECT_FALSE(raw.serialize(&message, &payload));
}

}  // namespace
}  // namespace svr::dds
