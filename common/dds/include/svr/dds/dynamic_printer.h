#pragma once

#include <cstddef>
#include <ostream>

#include <fastrtps/types/DynamicDataPtr.h>
#include <fastrtps/types/DynamicTypePtr.h>

namespace svr::dds {

struct PrintOptions {
  /// Sequences and arrays longer than this are summarised: their length and first elements.
  std::size_t max_elements = 32;
  /// How many leading elements a summary shows.
  std::size_t summary_elements = 8;
};

/// Writes @p data (of type @p type) as YAML-like text, one field per line, the way
/// `ros2 topic echo` does: nested structs indented, short primitive arrays inline
/// (`k: [1.0, 0.0, ...]`), long ones summarised (`data: <1048576 x uint8: 0, 1, 2, ...>`).
/// Works for every type Fast DDS can describe dynamically: compiled-in types and types
/// received from a remote type object alike.
void PrintDynamicData(eprosima::fastrtps::types::DynamicData& data,
                      const eprosima::fastrtps::types::DynamicType_ptr& type, std::ostream& out,
                      const PrintOptions& options = {});

}  // namespace svr::dds
