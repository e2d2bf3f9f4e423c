#include "svr/dds/topic_names.h"

#include <regex>
#include <stdexcept>

namespace svr::dds {
namespace {

constexpr const char* kRosTopicPrefix = "rt";

bool IsSegmentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsSegmentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

}  // namespace

std::string ToDdsTopicName(const std::string& ros_name) {
  auto reject = [&](const std::string& why) {
    throw std::invalid_argument("invalid ROS 2 topic name '" + ros_name + "': " + why);
  };
  if (ros_name.empty() || ros_name.front() != '/') reject("must be absolute (start with '/')");
  if (ros_name.size() == 1) reject("names no topic");
  if (ros_name.back() == '/') reject("must not end with '/'");
  bool segment_start = true;
  for (std::size_t i = 1; i < ros_name.size(); ++i) {
    const char c = ros_name[i];
    if (c == '/') {
      if (segment_start) reject("empty segment ('//')");
      segment_start = true;
      continue;
    }
    if (segment_start && !IsSegmentStart(c)) {
      reject(std::string("segment starts with '") + c + "' (must be a letter or '_')");
    }
    if (!IsSegmentChar(c)) reject(std::string("character '") + c + "' is not allowed");
    segment_start = false;
  }
  return kRosTopicPrefix + ros_name;
}

std::optional<std::string> ToRosTopicName(const std::string& dds_name) {
  const std::string prefix = std::string(kRosTopicPrefix) + "/";
  if (dds_name.compare(0, prefix.size(), prefix) != 0 || dds_name.size() == prefix.size()) {
    return std::nullopt;
  }
  return dds_name.substr(prefix.size() - 1);
}

std::optional<std::string> RosTypeNameFromDds(const std::string& dds_type_name) {
  static const std::regex kPattern(R"(^(\w+)::(msg|srv|action)::dds_::(\w+)_$)");
  std::smatch m;
  if (!std::regex_match(dds_type_name, m, kPattern)) return std::nullopt;
  return m[1].str() + "/" + m[2].str() + "/" + m[3].str();
}

std::optional<std::string> DdsTypeNameFromRos(const std::string& ros_type_name) {
  static const std::regex kPattern(R"(^(\w+)/(msg|srv|action)/(\w+)$)");
  std::smatch m;
  if (!std::regex_match(ros_type_name, m, kPattern)) return std::nullopt;
  return m[1].str() + "::" + m[2].str() + "::dds_::" + m[3].str() + "_";
}

}  // namespace svr::dds
