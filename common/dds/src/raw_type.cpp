#include "svr/dds/raw_type.h"

#include <cstring>

namespace svr::dds {

namespace rtps = eprosima::fastrtps::rtps;

// CDR encapsulation header: byte 1 is the representation id; odd ids are little endian.
constexpr std::size_t kEncapsulationBytes = 4;

RawPubSubType::RawPubSubType(const std::string& dds_type_name, std::uint32_t initial_payload_bytes) {
  setName(dds_type_name.c_str());
  m_typeSize = initial_payload_bytes;
  m_isGetKeyDefined = false;
  // The bytes carry no structure we could describe: announce no type information.
  auto_fill_type_object(false);
  auto_fill_type_information(false);
}

bool RawPubSubType::serialize(void* data, rtps::SerializedPayload_t* payload) {
  const auto& message = *static_cast<const RawMessage*>(data);
  if (message.bytes.size() < kEncapsulationBytes) return false;
  if (payload->max_size < message.bytes.size()) payload->reserve(static_cast<std::uint32_t>(message.bytes.size()));
  std::memcpy(payload->data, message.bytes.data(), message.bytes.size());
  payload->length = static_cast<std::uint32_t>(message.bytes.size());
  payload->encapsulation = (message.bytes[1] & 1U) != 0 ? CDR_LE : CDR_BE;
  return true;
}

bool RawPubSubType::deserialize(rtps::SerializedPayload_t* payload, void* data) {
  auto& message = *static_cast<RawMessage*>(data);
  message.bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<std::uint32_t()> RawPubSubType::getSerializedSizeProvider(void* data) {
  return [data]() { return static_cast<std::uint32_t>(static_cast<RawMessage*>(data)->bytes.size()); };
}

void* RawPubSubType::createData() { return new RawMessage(); }

void RawPubSubType::deleteData(void* data) { delete static_cast<RawMessage*>(data); }

bool RawPubSubType::getKey(void*, rtps::InstanceHandle_t*, bool) { return false; }

}  // namespace svr::dds
