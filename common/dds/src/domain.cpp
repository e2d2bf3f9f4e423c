#include "svr/dds/domain.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace svr::dds {

int DomainIdFromEnvironment() {
  for (const char* variable : {"SVR_DOMAIN_ID", "ROS_DOMAIN_ID"}) {
    const char* value = std::getenv(variable);
    if (value == nullptr || *value == '\0') continue;
    const std::string text(value);
    std::size_t consumed = 0;
    int id = -1;
    try {
      id = std::stoi(text, &consumed);
    } catch (const std::exception&) {
      consumed = 0;
    }
    if (consumed != text.size() || id < 0 || id > kMaxDomainId) {
      throw std::invalid_argument(std::string(variable) + "='" + text +
                                  "': expected an integer in [0, " +
                                  std::to_string(kMaxDomainId) + "]");
    }
    return id;
  }
  return 0;
}

}  // namespace svr::dds
