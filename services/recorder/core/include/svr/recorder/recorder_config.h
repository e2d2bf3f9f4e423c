#pragma once

#include <chrono>
#include <regex>
#include <string>
#include <vector>

#include "svr/base/config.h"
#include "svr/bag/bag_writer.h"

namespace svr::recorder {

/// Which topics to record and where. Defaults record nothing until told what: one of
/// `all`, `topics` or `regex` must select something.
struct RecorderConfig {
  std::string output;                 ///< bag folder to create; must not exist
  bool all = false;                   ///< every topic on the domain
  std::vector<std::string> topics;    ///< exact ROS 2 names
  std::string regex;                  ///< ECMAScript regex over ROS 2 names ("" = none)
  std::string exclude_regex;          ///< applied after the selection ("" = none)
  bool include_hidden = false;        ///< also ros_discovery_info and non-ROS DDS topics
  std::chrono::milliseconds discovery_period{200};  ///< how often new topics are looked for
  bag::BagWriterConfig writer;             ///< flush interval, queue bounds, splitting

  /// True if @p ros_topic is to be recorded. @throws std::regex_error never (checked by Validate).
  bool Selects(const std::string& ros_topic) const;

  /// @throws std::invalid_argument naming the field.
  void Validate() const;

  /// Reads the `recorder` keys of a YAML file (see deploy/config/recorder.yaml).
  /// @throws svr::ConfigError naming file, key and reason.
  static RecorderConfig FromConfig(const ConfigNode& root);
};

}  // namespace svr::recorder
