#include "svr/recorder/recorder_config.h"

#include <algorithm>
#include <stdexcept>

namespace svr::recorder {

bool RecorderConfig::Selects(const std::string& ros_topic) const {
  bool selected = all || std::find(topics.begin(), topics.end(), ros_topic) != topics.end() ||
                  (!regex.empty() && std::regex_search(ros_topic, std::regex(regex)));
  if (selected && !exclude_regex.empty() && std::regex_search(ros_topic, std::regex(exclude_regex))) selected = false;
  return selected;
}

void RecorderConfig::Validate() const {
  if (output.empty()) throw std::invalid_argument("recorder: output (the bag folder) must be set");
  if (!all && topics.empty() && regex.empty()) {
    throw std::invalid_argument("recorder: nothing selected: set all, topics or regex");
  }
  for (const auto& [field, pattern] : {std::pair<const char*, const std::string*>{"regex", &regex},
                                       {"exclude_regex", &exclude_regex}}) {
    try {
      if (!pattern->empty()) std::regex check(*pattern);
    } catch (const std::regex_error& error) {
      throw std::invalid_argument(std::string("recorder: ") + field + " '" + *pattern + "' is not a valid regex: " +
                                  error.what());
    }
  }
  if (discovery_period.count() <= 0) throw std::invalid_argument("recorder: discovery_period_ms must be > 0");
  bag::BagWriterConfig check = writer;
  check.directory = output;
  check.Validate();
}

RecorderConfig RecorderConfig::FromConfig(const ConfigNode& root) {
  RecorderConfig config;
  const ConfigNode node = root.Child("recorder");
  config.output = node.Get<std::string>("output", config.output);
  config.all = node.Get<bool>("all", config.all);
  config.topics = node.Get<std::vector<std::string>>("topics", config.topics);
  for (const std::string& topic : config.topics) {
    if (topic.empty() || topic.front() != '/') throw node.Error("topics", "'" + topic + "' is not an absolute ROS 2 name");
  }
  config.regex = node.Get<std::string>("regex", config.regex);
  config.exclude_regex = node.Get<std::string>("exclude_regex", config.exclude_regex);
  config.include_hidden = node.Get<bool>("include_hidden", config.include_hidden);
  config.discovery_period = std::chrono::milliseconds(
      node.GetInRange<int>("discovery_period_ms", 10, 60000, static_cast<int>(config.discovery_period.count())));
  config.writer.flush_interval = std::chrono::milliseconds(
      node.GetInRange<int>("flush_interval_ms", 1, 60000, static_cast<int>(config.writer.flush_interval.count())));
  config.writer.queue_capacity_messages = static_cast<std::size_t>(node.GetInRange<std::int64_t>(
      "queue_capacity_messages", 1, 100000000, static_cast<std::int64_t>(config.writer.queue_capacity_messages)));
  config.writer.queue_capacity_bytes = static_cast<std::size_t>(
      node.GetInRange<std::int64_t>("queue_capacity_mb", 1, 1 << 20,
                                    static_cast<std::int64_t>(config.writer.queue_capacity_bytes >> 20)))
                                   << 20;
  config.writer.max_file_bytes =
      static_cast<std::uint64_t>(node.GetInRange<std::int64_t>("max_file_mb", 0, 1 << 30, 0)) << 20;
  config.writer.max_file_duration = std::chrono::seconds(node.GetInRange<std::int64_t>("max_file_duration_s", 0, 1 << 30, 0));
  root.RejectUnknownKeys();
  return config;  // Validate() once the command line has had its say (output, topics)
}

}  // namespace svr::recorder
