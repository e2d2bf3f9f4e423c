#pragma once

// The DDS side of playing a bag (library svr_bag_dds): one raw writer per played topic, the
// CDR bytes published as recorded. Used by `svr bag play`, the sensor gateway's replay source
// and the recorder benchmark, so all three publish a bag the same way.
//
// Topics the player hands over from threads of their own (BagPlayer::own_thread_topics: clouds,
// images) get their writers in a second participant: a participant sends one message at a
// time (Fast DDS's per-participant send mutex), and with 4 MiB shared-memory messages a 634 KB
// cloud is one send, so in the first participant the IMU's publish would wait for it.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "svr/bag/bag_player.h"
#include "svr/bag/bag_writer.h"
#include "svr/dds/node.h"
#include "svr/dds/qos.h"
#include "svr/dds/raw_type.h"

namespace svr::bag {

/// Where one bag topic goes.
struct PublishRoute {
  std::string topic;  ///< DDS-side ROS 2 topic name (a remap target, or the bag's name)
  dds::TopicQos qos;
};

/// The QoS a topic was recorded with (rosbag2's offered_qos_profiles): best effort if the
/// recording says so, else reliable; transient local (keep last 1) if it says so, else keep
/// last 100. Reliable when the bag says nothing.
dds::TopicQos RecordedQos(const TopicInfo& topic);

class BagPublisher {
 public:
  /// Creates a writer for every topic of @p routes (bag topic -> route) with the bag's type.
  /// @param node the participant of the small topics; the large topics' participant is made on
  ///        its domain, named node.name() + @p large_suffix, without a heartbeat.
  /// @param large_topics bag topics whose writers go to that participant (own_thread_topics()).
  /// @throws std::invalid_argument for a routed topic the bag does not have or whose type is
  ///         not a ROS 2 "pkg/msg/Name"; what dds::Node throws for a writer it cannot create.
  BagPublisher(dds::Node& node, const BagInfo& info, const std::map<std::string, PublishRoute>& routes,
               const std::vector<std::string>& large_topics, const std::string& large_suffix = "_large");
  ~BagPublisher();
  BagPublisher(const BagPublisher&) = delete;
  BagPublisher& operator=(const BagPublisher&) = delete;

  /// Publishes @p message on its topic's writer. Safe to call concurrently for different
  /// topics (BagPlayer's threads). @returns false, counting it in failed(), if the writer
  /// refused it; @throws std::out_of_range for a topic without a route.
  bool Publish(const BagMessage& message);
  /// Whether every writer has matched a reader.
  bool AllMatched() const;
  std::uint64_t failed() const { return failed_.load(); }
  /// The DDS topic each bag topic goes to.
  const std::map<std::string, PublishRoute>& routes() const { return routes_; }

 private:
  std::map<std::string, PublishRoute> routes_;
  std::unique_ptr<dds::Node> large_node_;
  std::map<std::string, std::unique_ptr<dds::Publisher<dds::RawMessage>>> writers_;  // by bag topic
  std::atomic<std::uint64_t> failed_{0};
};

}  // namespace svr::bag
