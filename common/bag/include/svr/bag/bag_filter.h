#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "svr/bag/bag_reader.h"

namespace svr::bag {

struct FilterOptions {
  std::optional<double> start_s;    ///< keep messages at or after this offset from the bag start
  std::optional<double> end_s;      ///< keep messages before this offset
  std::vector<std::string> topics;  ///< keep only these (empty = all)
};

/// Copies the selected messages of @p input (folder or .db3) into a new bag folder @p output,
/// byte for byte, with the topics' types and QoS. Returns the new bag's info.
/// @throws std::invalid_argument for an empty range or an unknown topic; std::runtime_error
///         naming the path if a bag cannot be read or written.
BagInfo FilterBag(const std::string& input, const std::string& output, const FilterOptions& options);

}  // namespace svr::bag
