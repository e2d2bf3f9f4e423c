#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>

namespace svr::dds {

/// One sample as it travels: the serialized CDR payload including its 4-byte encapsulation
/// header — the same bytes rosbag2 stores in `messages.data`.
struct RawMessage {
  std::vector<std::uint8_t> bytes;
};

/// A type support that knows a type only by its DDS name and moves samples as bytes.
/// It lets a process read or write a topic without the type compiled in (recorder, `svr
/// topic hz/bw`, bag replay). It announces no type information, like a ROS 2 endpoint, so it
/// matches any writer or reader of the same type name.
class RawPubSubType : public eprosima::fastdds::dds::TopicDataType {
 public:
  /// @param dds_type_name e.g. "sensor_msgs::msg::dds_::Imu_"
  /// @param initial_payload_bytes the history preallocation; larger samples reallocate.
  explicit RawPubSubType(const std::string& dds_type_name, std::uint32_t initial_payload_bytes = 4096);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

}  // namespace svr::dds
