#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <typeindex>
#include <vector>

#include <fastrtps/types/DynamicTypePtr.h>


#include "svr/dds/graph.h"
#include "svr/dds/qos.h"
#include "svr/dds/raw_type.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace svr::dds {

struct NodeOptions {
  /// Process name: the DDS participant name (what `svr node list` shows) and the
  /// heartbeat's `node` field. Must be non-empty.
  std::string name;
  /// DDS domain; default DomainIdFromEnvironment() (SVR_DOMAIN_ID, ROS_DOMAIN_ID, 0).
  std::optional<int> domain_id;
  /// Period of svr_msgs/Heartbeat on /svr/heartbeat; zero disables the heartbeat.
  std::chrono::milliseconds heartbeat_period{1000};
  /// When true, Now() follows rosgraph_msgs/Clock on /clock instead of the system clock.
  bool use_sim_time = false;
};

/// Health the node reports in its heartbeat (svr_msgs/Heartbeat STATE_*).
enum class Health : std::uint8_t { kStarting = 0, kOk = 1, kWarn = 2, kError = 3, kStopping = 4 };

/// Per-sample metadata from DDS.
struct MessageInfo {
  std::int64_t source_timestamp_ns = 0;     ///< writer's clock when written
  std::int64_t reception_timestamp_ns = 0;  ///< reader's clock when received
};

/// A named count reported in the heartbeat; increments are lock-free.
using Counter = std::atomic<std::uint64_t>;

namespace detail {
struct NodeImpl;
struct NodeExtras;
class WriterEndpoint;
class ReaderEndpoint;
}  // namespace detail

/// Typed writer for one topic. Publishing never throws: a failed write is counted
/// (`<topic> publish_failed`) and returns false.
template <class Msg>
class Publisher {
 public:
  explicit Publisher(std::unique_ptr<detail::WriterEndpoint> endpoint) : endpoint_(std::move(endpoint)) {}
  bool Publish(const Msg& message);
  /// Number of matched remote or local readers.
  int MatchedReaders() const;

 private:
  std::unique_ptr<detail::WriterEndpoint> endpoint_;
};

/// A subscription; samples are delivered to its callback until it is destroyed.
/// Callbacks run on a Fast DDS receive thread: keep them short, hand long work off.
/// A callback that throws drops that sample: the drop is counted (`<topic> dropped_invalid`)
/// and logged (rate-limited), never silent, never fatal.
class Subscription {
 public:
  explicit Subscription(std::unique_ptr<detail::ReaderEndpoint> endpoint);
  ~Subscription();
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

  std::uint64_t received() const;
  std::uint64_t dropped_invalid() const;
  std::uint64_t lost() const;
  std::uint64_t deadline_missed() const;
  int MatchedWriters() const;

 private:
  std::unique_ptr<detail::ReaderEndpoint> endpoint_;
};

/// One DDS participant per process, with typed publishers and subscriptions, ROS 2 topic
/// naming, the QoS classes of qos.h, a heartbeat and a discovery graph.
///
/// Transports: shared memory (segments sized for megabyte samples) plus UDPv4 for other
/// hosts, unless FASTRTPS_DEFAULT_PROFILES_FILE provides a participant profile named
/// "svr_participant", which then replaces the whole participant QoS.
///
/// Endpoints keep the participant alive, so destruction order does not matter; the
/// participant and its shared-memory segments are released when the node and all its
/// endpoints are gone.
class Node {
 public:
  /// @throws DdsError if the participant cannot be created (message names domain and cause).
  /// @throws std::invalid_argument on an empty name or a bad domain variable.
  explicit Node(NodeOptions options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// @param topic absolute ROS 2 topic name, e.g. "/svr/real/imu".
  /// @throws std::invalid_argument for a bad topic name, DdsError if Fast DDS refuses.
  template <class Msg>
  std::unique_ptr<Publisher<Msg>> CreatePublisher(const std::string& topic, const TopicQos& qos) {
    return std::make_unique<Publisher<Msg>>(MakeWriter(std::type_index(typeid(Msg)), "", topic, qos));
  }

  template <class Msg>
  std::unique_ptr<Subscription> CreateSubscription(const std::string& topic, const TopicQos& qos,
                                                   std::function<void(const Msg&, const MessageInfo&)> callback) {
    return std::make_unique<Subscription>(MakeReader(
        std::type_index(typeid(Msg)), "", topic, qos,
        [callback = std::move(callback)](const void* sample, const MessageInfo& info) {
          callback(*static_cast<const Msg*>(sample), info);
        }));
  }

  /// Writes pre-serialized CDR samples (encapsulation header included) of a type known only
  /// by its DDS name — bag replay, bridges.
  std::unique_ptr<Publisher<RawMessage>> CreateRawPublisher(const std::string& topic, const std::string& dds_type_name,
                                                            const TopicQos& qos);
  /// Reads samples of any type as bytes (recorder, `svr topic hz/bw`).
  std::unique_ptr<Subscription> CreateRawSubscription(const std::string& topic, const std::string& dds_type_name,
                                                      const TopicQos& qos,
                                                      std::function<void(const RawMessage&, const MessageInfo&)> callback);

  /// A node-wide counter reported in the heartbeat under @p name; created on first use.
  Counter& GetCounter(const std::string& name);
  /// Health and reason reported in the next heartbeats.
  void SetHealth(Health health, const std::string& message = "");

  /// Whether a @p what sample stamped @p stamp_ns is from the future (svr::StampFromTheFuture
  /// against Now()): then it is counted ("<what> from the future") and logged, and the caller
  /// drops it.
  bool RejectFromTheFuture(const std::string& what, std::int64_t stamp_ns);

  /// Nanoseconds since the epoch: sim time from /clock when use_sim_time (0 before the first
  /// clock sample), the system clock otherwise.
  std::int64_t Now() const;

  /// Blocks until Now() >= @p time_ns (true), or until @p max_wall_wait of wall time passed
  /// (false), so a caller can check for shutdown while a simulation is paused. With sim time
  /// each /clock sample wakes it; otherwise it sleeps on the system clock.
  bool SleepUntil(std::int64_t time_ns, std::chrono::milliseconds max_wall_wait) const;

  const std::string& name() const;
  int domain_id() const;
  /// What this participant has discovered on the domain so far.
  GraphSnapshot Graph() const;
  /// The dynamic type built from a type object some remote writer announced for
  /// @p dds_type_name, or null if none was announced (ROS 2 endpoints announce none) or
  /// Fast DDS could not build it (e.g. nested types whose objects were not sent).
  eprosima::fastrtps::types::DynamicType_ptr DiscoveredType(const std::string& dds_type_name) const;
  /// For tools that need raw Fast DDS access (e.g. dynamic types). Owned by the node.
  eprosima::fastdds::dds::DomainParticipant& participant();

  /// The generic entry points behind the templates; @p dds_type_name is used when
  /// @p cpp_type is the RawMessage type.
  std::unique_ptr<detail::WriterEndpoint> MakeWriter(std::type_index cpp_type, const std::string& dds_type_name,
                                                     const std::string& topic, const TopicQos& qos);
  std::unique_ptr<detail::ReaderEndpoint> MakeReader(std::type_index cpp_type, const std::string& dds_type_name,
                                                     const std::string& topic, const TopicQos& qos,
                                                     std::function<void(const void*, const MessageInfo&)> callback);

 private:
  std::shared_ptr<detail::NodeImpl> impl_;
  std::unique_ptr<detail::NodeExtras> extras_;  // heartbeat and sim clock; stopped first
};

namespace detail {

/// Type-erased writer; Publisher<Msg> is a typed view on it.
class WriterEndpoint {
 public:
  virtual ~WriterEndpoint() = default;
  virtual bool Write(const void* sample) = 0;
  virtual int MatchedReaders() const = 0;
};

/// Type-erased reader with its counters.
class ReaderEndpoint {
 public:
  virtual ~ReaderEndpoint() = default;
  virtual std::uint64_t received() const = 0;
  virtual std::uint64_t dropped_invalid() const = 0;
  virtual std::uint64_t lost() const = 0;
  virtual std::uint64_t deadline_missed() const = 0;
  virtual int MatchedWriters() const = 0;
};

}  // namespace detail

template <class Msg>
bool Publisher<Msg>::Publish(const Msg& message) {
  return endpoint_->Write(&message);
}

template <class Msg>
int Publisher<Msg>::MatchedReaders() const {
  return endpoint_->MatchedReaders();
}

}  // namespace svr::dds
