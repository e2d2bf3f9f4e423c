#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "svr/recorder/recorder_config.h"
#include "svr/dds/node.h"
#include "svr/bag/bag_writer.h"

namespace svr::recorder {

/// Subscribes, as bytes, to every selected topic the domain shows — including topics that
/// appear later — and hands each sample to the bag::BagWriter with its receive time. Types need
/// not be compiled in: the DDS type name comes from discovery.
class RecorderNode {
 public:
  /// @throws std::invalid_argument for a bad config, std::runtime_error if the bag cannot be created.
  RecorderNode(dds::Node& node, RecorderConfig config);
  ~RecorderNode();

  /// Looks for new topics and subscribes to them; call every discovery_period.
  /// @return the number of topics newly recorded.
  int DiscoverTopics();
  /// Copies the writer's counters into the node's heartbeat counters and health.
  void ReportHealth();
  /// Stops the subscriptions and closes the bag (metadata.yaml written).
  void Close();

  bag::WriterStats stats() const { return writer_.stats(); }
  std::set<std::string> recorded_topics() const;

 private:
  dds::Node& node_;
  RecorderConfig config_;
  bag::BagWriter writer_;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<dds::Subscription>> subscriptions_;  // by ROS topic
  std::set<std::string> refused_;  // topics seen but not recordable (logged once)
  bool closed_ = false;
};

}  // namespace svr::recorder
