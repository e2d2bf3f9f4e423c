#include "svr/bag/bag_publisher.h"

#include <algorithm>
#include <stdexcept>

#include "svr/dds/topic_names.h"

namespace svr::bag {

namespace {

// rmw's enum values in rosbag2's offered_qos_profiles YAML.
constexpr const char* kBestEffort = "reliability: 2";
constexpr const char* kTransientLocal = "durability: 1";
constexpr int kVolatileDepth = 100;  // as deep as the recorder's readers

const TopicInfo& FindTopic(const BagInfo& info, const std::string& name) {
  for (const auto& [topic, count] : info.topics) {
    if (topic.name == name) return topic;
  }
  throw std::invalid_argument("bag publisher: the bag has no topic " + name);
}

}  // namespace

dds::TopicQos RecordedQos(const TopicInfo& topic) {
  const bool best_effort = topic.offered_qos_profiles.find(kBestEffort) != std::string::npos;
  const bool transient_local = topic.offered_qos_profiles.find(kTransientLocal) != std::string::npos;
  const dds::TopicQos qos = transient_local ? dds::TopicQos::Static(1) : dds::TopicQos::State();
  return qos.WithReliable(!best_effort).WithDepth(transient_local ? 1 : kVolatileDepth);
}

BagPublisher::BagPublisher(dds::Node& node, const BagInfo& info, const std::map<std::string, PublishRoute>& routes,
                           const std::vector<std::string>& large_topics, const std::string& large_suffix)
    : routes_(routes) {
  for (const auto& [bag_topic, route] : routes_) {
    const TopicInfo& topic = FindTopic(info, bag_topic);
    const std::optional<std::string> dds_type = dds::DdsTypeNameFromRos(topic.type);
    if (!dds_type) {
      throw std::invalid_argument("bag publisher: topic " + topic.name + " has type '" + topic.type +
                                  "', not pkg/msg/Name");
    }
    const bool large = std::find(large_topics.begin(), large_topics.end(), bag_topic) != large_topics.end();
    if (large && !large_node_) {
      dds::NodeOptions options;
      options.name = node.name() + large_suffix;
      options.domain_id = node.domain_id();
      options.heartbeat_period = std::chrono::milliseconds(0);
      large_node_ = std::make_unique<dds::Node>(options);
    }
    writers_[bag_topic] = (large ? *large_node_ : node).CreateRawPublisher(route.topic, *dds_type, route.qos);
  }
}

BagPublisher::~BagPublisher() {
  writers_.clear();  // the writers before their participant
  large_node_.reset();
}

bool BagPublisher::Publish(const BagMessage& message) {
  dds::RawMessage raw;  // per call: BagPlayer calls from several threads
  raw.bytes = message.serialized;
  const bool ok = writers_.at(message.topic)->Publish(raw);
  if (!ok) failed_.fetch_add(1);
  return ok;
}

bool BagPublisher::AllMatched() const {
  return std::all_of(writers_.begin(), writers_.end(), [](const auto& w) { return w.second->MatchedReaders() > 0; });
}

}  // namespace svr::bag
