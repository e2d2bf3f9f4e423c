#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <stdexcept>
#include <vector>

#include <fastrtps/types/DynamicTypePtr.h>

namespace svr::dds {

struct PrintOptions {
  /// Sequences and arrays longer than this are summarised: their length and first elements.
  std::size_t max_elements = 32;
  /// How many leading elements a summary shows.
  std::size_t summary_elements = 8;
};

/// The payload does not hold a sample of the given type (truncated, wrong type, bad
/// encapsulation); the message says where decoding stopped.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Decodes one serialized sample (CDR with its 4-byte encapsulation header, as RawMessage
/// holds it) using @p type only as a description, and writes it as YAML-like text the way
/// `ros2 topic echo` does: nested structs indented, short primitive arrays inline
/// (`k: [1.0, 0.0, ...]`), long ones summarised (`data: <1048576 x uint8: 0, 1, ...>`).
///
/// It walks the bytes directly instead of building a DynamicData, so a 1 MB point cloud is
/// skipped over rather than materialised element by element. Works for compiled-in types
/// and types described by a remote type object alike (structs, primitives, strings,
/// sequences, arrays; plain CDR, i.e. final/appendable XCDR1 as ROS 2 uses).
/// @throws DecodeError if the bytes do not decode as @p type.
void PrintCdr(const std::vector<std::uint8_t>& serialized, const eprosima::fastrtps::types::DynamicType_ptr& type,
              std::ostream& out, const PrintOptions& options = {});

}  // namespace svr::dds
