#include "recorder_node.h"

#include <spdlog/spdlog.h>

#include <sstream>

#include "svr/dds/topic_names.h"

namespace svr::recorder {

RecorderNode::RecorderNode(dds::Node& node, RecorderConfig config)
    : node_(node), config_((config.Validate(), std::move(config))), writer_([this] {
        bag::BagWriterConfig writer = config_.writer;
        writer.directory = config_.output;
        return writer;
      }()) {
  spdlog::info("recording to {} (flush every {} ms)", config_.output, config_.writer.flush_interval.count());
}

RecorderNode::~RecorderNode() { Close(); }

int RecorderNode::DiscoverTopics() {
  struct Candidate {
    std::string dds_type;
    bool all_reliable = true;
    bool any_transient_local = false;
    bool conflicting_types = false;
  };
  std::map<std::string, Candidate> candidates;  // ROS topic -> what its writers offer
  for (const dds::DiscoveredEndpoint& endpoint : node_.Graph().endpoints) {
    if (!endpoint.is_writer) continue;
    const auto ros_topic = dds::ToRosTopicName(endpoint.dds_topic);
    if (!ros_topic || (!config_.include_hidden && endpoint.dds_topic == "ros_discovery_info")) continue;
    if (!config_.Selects(*ros_topic)) continue;
    Candidate& candidate = candidates[*ros_topic];
    if (!candidate.dds_type.empty() && candidate.dds_type != endpoint.dds_type) candidate.conflicting_types = true;
    candidate.dds_type = endpoint.dds_type;
    candidate.all_reliable = candidate.all_reliable && endpoint.reliable;
    candidate.any_transient_local = candidate.any_transient_local || endpoint.transient_local;
  }
  int added = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) return 0;
  for (const auto& [topic, candidate] : candidates) {
    if (subscriptions_.count(topic) != 0 || refused_.count(topic) != 0) continue;
    const auto ros_type = dds::RosTypeNameFromDds(candidate.dds_type);
    if (candidate.conflicting_types || !ros_type) {
      refused_.insert(topic);
      node_.GetCounter("recorder topics_refused") += 1;
      spdlog::error("not recording {}: {}", topic,
                    candidate.conflicting_types ? "its writers disagree on the type"
                                                : "type " + candidate.dds_type + " has no ROS 2 name");
      continue;
    }
    // Match what the writers offer: a reliable reader for reliable writers (nothing lost),
    // best effort otherwise (a reliable reader would not match them), transient local to
    // get latched samples.
    dds::TopicQos qos = candidate.any_transient_local ? dds::TopicQos::Static(1) : dds::TopicQos::Sensor(100);
    qos = qos.WithReliable(candidate.all_reliable).WithDepth(100);
    writer_.AddTopic({topic, *ros_type, "cdr", bag::OfferedQosYaml(candidate.all_reliable, candidate.any_transient_local)});
    subscriptions_[topic] = node_.CreateRawSubscription(
        topic, candidate.dds_type, qos, [this, topic = topic](const dds::RawMessage& message, const dds::MessageInfo&) {
          // Receive time on the recorder's clock, as rosbag2 records it.
          writer_.Write(topic, node_.Now(), message.bytes);
        });
    spdlog::info("recording {} [{}] ({})", topic, *ros_type, qos.Describe());
    ++added;
  }
  return added;
}

void RecorderNode::ReportHealth() {
  const bag::WriterStats stats = writer_.stats();
  node_.GetCounter("recorder messages_written").store(stats.messages_written);
  node_.GetCounter("recorder bytes_written").store(stats.bytes_written);
  node_.GetCounter("recorder dropped_queue_full").store(stats.dropped_queue_full);
  node_.GetCounter("recorder queue_depth").store(stats.queue_depth);
  if (stats.dropped_queue_full > 0) {
    node_.SetHealth(dds::Health::kWarn, std::to_string(stats.dropped_queue_full) + " messages dropped: queue full");
  } else {
    node_.SetHealth(dds::Health::kOk, std::to_string(stats.topics.size()) + " topics");
  }
}

void RecorderNode::Close() {
  std::map<std::string, std::unique_ptr<dds::Subscription>> subscriptions;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return;
    closed_ = true;
    subscriptions.swap(subscriptions_);
  }
  subscriptions.clear();  // no callback runs after this
  writer_.Close();
  const bag::WriterStats stats = writer_.stats();
  spdlog::info("closed {}: {} messages, {} bytes, {} dropped (queue full), {} file(s)", config_.output,
               stats.messages_written, stats.bytes_written, stats.dropped_queue_full, stats.files);
}

std::set<std::string> RecorderNode::recorded_topics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::set<std::string> topics;
  for (const auto& [topic, subscription] : subscriptions_) topics.insert(topic);
  return topics;
}

}  // namespace svr::recorder
