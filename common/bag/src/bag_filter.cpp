#include "svr/bag/bag_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "svr/bag/bag_writer.h"

namespace svr::bag {

BagInfo FilterBag(const std::string& input, const std::string& output, const FilterOptions& options) {
  if (options.start_s && options.end_s && *options.end_s <= *options.start_s) {
    throw std::invalid_argument("filter: end " + std::to_string(*options.end_s) + " s is not after start " +
                                std::to_string(*options.start_s) + " s");
  }
  BagReader reader(input);
  const BagInfo info = reader.Info();
  for (const std::string& topic : options.topics) {
    const bool known = std::any_of(info.topics.begin(), info.topics.end(), [&](const auto& t) { return t.first.name == topic; });
    if (!known) throw std::invalid_argument("filter: the bag has no topic " + topic);
  }
  reader.SetTopicFilter(options.topics);
  const auto offset_ns = [&](double s) { return info.starting_time_ns + static_cast<std::int64_t>(std::llround(s * 1e9)); };
  const std::int64_t from = options.start_s ? offset_ns(*options.start_s) : std::numeric_limits<std::int64_t>::min();
  const std::int64_t to = options.end_s ? offset_ns(*options.end_s) : std::numeric_limits<std::int64_t>::max();

  BagWriterConfig config;
  config.directory = output;
  // A copy must not drop anything: the queue holds the whole selection if it has to.
  config.queue_capacity_messages = std::max<std::size_t>(config.queue_capacity_messages, info.message_count + 1);
  config.queue_capacity_bytes = std::max<std::size_t>(config.queue_capacity_bytes, info.size_bytes + 1);
  BagWriter writer(config);
  for (const auto& [topic, count] : info.topics) {
    if (options.topics.empty() || std::find(options.topics.begin(), options.topics.end(), topic.name) != options.topics.end()) {
      writer.AddTopic(topic);
    }
  }
  while (auto message = reader.ReadNext()) {
    if (message->receive_time_ns < from || message->receive_time_ns >= to) continue;
    if (!writer.Write(message->topic, message->receive_time_ns, std::move(message->serialized))) {
      throw std::runtime_error("filter: writing " + output + " refused a message (" +
                               std::to_string(writer.stats().dropped_queue_full) + " dropped)");
    }
  }
  writer.Close();
  return BagReader(output).Info();
}

}  // namespace svr::bag
