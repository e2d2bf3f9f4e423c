#include "svr/dds/dynamic_printer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>


#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "svr/dds/type_registry.h"

namespace svr::dds {
namespace {

using ::testing::HasSubstr;
namespace types = eprosima::fastrtps::types;

/// The bytes the generated type support puts on the wire for @p message.
template <class Msg>
std::vector<std::uint8_t> Serialize(Msg& message, const RegisteredType& type) {
  auto generated = TypeRegistry::Instance().MakeTypeSupport(type);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(generated->getSerializedSizeProvider(&message)());
  EXPECT_TRUE(generated->serialize(&message, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

/// Serializes @p message with its generated type and prints the bytes with the dynamic type.
template <class Msg>
std::string PrintThroughDynamicType(Msg& message, const std::string& ros_name, PrintOptions options = {}) {
  const auto& registry = TypeRegistry::Instance();
  const RegisteredType& type = *registry.FindByRosName(ros_name);
  std::ostringstream text;
  PrintCdr(Serialize(message, type), registry.MakeDynamicType(type), text, options);
  return text.str();
}

TEST(PrintCdr, PrintsNestedFieldsIndentedLikeRos2Echo) {
  sensor_msgs::msg::Imu imu;
  imu.header().stamp().sec(12);
  imu.header().stamp().nanosec(500);
  imu.header().frame_id("imu_link");
  imu.angular_velocity().z(0.5);
  imu.orientation().w(1.0);
  imu.orientation_covariance()[4] = 7.25;
  const std::string text = PrintThroughDynamicType(imu, "sensor_msgs/msg/Imu");
  EXPECT_THAT(text, HasSubstr("header:\n  stamp:\n    sec: 12\n    nanosec: 500\n  frame_id: imu_link\n"));
  EXPECT_THAT(text, HasSubstr("angular_velocity:\n  x: 0.0\n  y: 0.0\n  z: 0.5\n"));
  EXPECT_THAT(text, HasSubstr("  w: 1.0\n"));
  EXPECT_THAT(text, HasSubstr("orientation_covariance: [0.0, 0.0, 0.0, 0.0, 7.25, 0.0, 0.0, 0.0, 0.0]\n"));
}

TEST(PrintCdr, SummarisesLongArraysAndListsStructSequences) {
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header().frame_id("lidar");
  cloud.width(250);
  cloud.height(1);
  sensor_msgs::msg::PointField x;
  x.name("x");
  x.offset(0);
  x.datatype(7);
  x.count(1);
  sensor_msgs::msg::PointField y = x;
  y.name("y");
  y.offset(4);
  cloud.fields() = {x, y};
  cloud.is_bigendian(false);
  cloud.point_step(8);
  cloud.row_step(2000);
  cloud.data().resize(2000);
  for (std::size_t i = 0; i < cloud.data().size(); ++i) cloud.data()[i] = static_cast<std::uint8_t>(i % 251);
  cloud.is_dense(true);
  PrintOptions options;
  options.max_elements = 32;
  options.summary_elements = 4;
  const std::string text = PrintThroughDynamicType(cloud, "sensor_msgs/msg/PointCloud2", options);
  EXPECT_THAT(text, HasSubstr("fields:\n- name: x\n  offset: 0\n  datatype: 7\n  count: 1\n- name: y\n  offset: 4\n"));
  EXPECT_THAT(text, HasSubstr("is_bigendian: false\n"));
  EXPECT_THAT(text, HasSubstr("data: <2000 x uint8: 0, 1, 2, 3, ...>\n"));
  EXPECT_THAT(text, HasSubstr("is_dense: true\n"));
}

TEST(PrintCdr, QuotesStringsThatYamlWouldMisread) {
  sensor_msgs::msg::Imu imu;
  imu.header().frame_id("a: b");
  const std::string text = PrintThroughDynamicType(imu, "sensor_msgs/msg/Imu");
  EXPECT_THAT(text, HasSubstr("frame_id: 'a: b'\n"));
}

TEST(PrintCdr, RejectsTruncatedPayloadsSayingWhere) {
  sensor_msgs::msg::Imu imu;
  imu.header().frame_id("imu_link");
  const auto& registry = TypeRegistry::Instance();
  const RegisteredType& type = *registry.FindByRosName("sensor_msgs/msg/Imu");
  std::vector<std::uint8_t> bytes = Serialize(imu, type);
  bytes.resize(bytes.size() / 2);
  std::ostringstream text;
  try {
    PrintCdr(bytes, registry.MakeDynamicType(type), text);
    ADD_FAILURE() << "decoded a truncated Imu";
  } catch (const DecodeError& error) {
    EXPECT_THAT(error.what(), HasSubstr("does not decode as sensor_msgs::msg::dds_::Imu_"));
  }
  EXPECT_TRUE(text.str().empty()) << "partial output must not be printed";
}

TEST(PrintCdr, RejectsUnknownEncapsulations) {
  const auto& registry = TypeRegistry::Instance();
  const auto type = registry.MakeDynamicType(*registry.FindByRosName("builtin_interfaces/msg/Time"));
  std::ostringstream text;
  EXPECT_THROW(PrintCdr({0x00, 0x03, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0}, type, text), DecodeError);  // PL_CDR_LE
  EXPECT_THROW(PrintCdr({0x00}, type, text), DecodeError);
  PrintCdr({0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0}, type, text);  // CDR_LE
  EXPECT_EQ(text.str(), "sec: 1\nnanosec: 2\n");
}

TEST(PrintCdr, ReadsBigEndianPayloads) {
  const auto& registry = TypeRegistry::Instance();
  const auto type = registry.MakeDynamicType(*registry.FindByRosName("builtin_interfaces/msg/Time"));
  std::ostringstream text;
  PrintCdr({0x00, 0x00, 0x00, 0x00, 0, 0, 0, 1, 0, 0, 1, 0}, type, text);  // CDR_BE
  EXPECT_EQ(text.str(), "sec: 1\nnanosec: 256\n");
}

}  // namespace
}  // namespace svr::dds
