#pragma once

#include <stdexcept>

namespace svr::dds {

/// A DDS entity could not be created or configured; the message names the entity and why.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace svr::dds
