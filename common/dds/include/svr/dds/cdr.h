#pragma once

// A generated message <-> its serialized CDR bytes (with the 4-byte encapsulation header): the
// bytes a RawMessage carries and rosbag2 stores in `messages.data`. For code that reads bags or
// raw samples with the type compiled in (`svr bag plot-trajectory`, tests).

#include <cstdint>
#include <cstring>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace svr::dds {

/// Decodes @p bytes into @p out with the generated type support @p PubSubType (e.g.
/// nav_msgs::msg::OdometryPubSubType for nav_msgs::msg::Odometry).
/// @return false when the bytes do not decode: fewer than the 4 header bytes, a bad
///         encapsulation, a truncated body or an absurd sequence length (whatever the
///         generated code or fastcdr throws is caught). @p out is unspecified then.
/// The type support and the payload buffer are kept per thread and message type, the buffer
/// grown to the largest message decoded: a fresh 1 MB buffer per camera frame cost a calloc,
/// page faults and an munmap each (a sixth of `svr bag export`'s time at 640 x 480).
template <class PubSubType, class Msg>
bool DecodeCdr(const std::vector<std::uint8_t>& bytes, Msg& out) {
  if (bytes.size() < 4) return false;
  static thread_local PubSubType type;
  static thread_local eprosima::fastrtps::rtps::SerializedPayload_t payload;
  payload.reserve(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<std::uint32_t>(bytes.size());
  payload.pos = 0;
  try {
    return type.deserialize(&payload, &out);
  } catch (...) {
    return false;
  }
}

/// The CDR bytes of @p message (little endian, with the encapsulation header), as a writer of
/// @p PubSubType would send them. Returns an empty vector if serialization fails.
template <class PubSubType, class Msg>
std::vector<std::uint8_t> EncodeCdr(const Msg& message) {
  PubSubType type;
  Msg copy = message;  // the type-support API takes a non-const void*
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&copy)());
  if (!type.serialize(&copy, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

}  // namespace svr::dds
