#include "svr/dds/node.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <spdlog/spdlog.h>

#include "qos_fastdds.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "svr/base/log_throttle.h"
#include "svr/base/time.h"
#include "svr/dds/domain.h"
#include "svr/dds/error.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/dds/type_registry.h"
#include "svr_msgs/msg/Heartbeat.h"

namespace svr::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace types = eprosima::fastrtps::types;

namespace {

// Shared memory sized for megabyte samples: Fast DDS's 512 KiB default segment drops
// large point clouds and images (1 MiB clouds at p50 0.68 ms between processes this way,
// docs/benchmarks.md "DDS transport").
constexpr std::uint32_t kShmSegmentBytes = 16U * 1024U * 1024U;
constexpr std::uint32_t kShmMaxMessageBytes = 4U * 1024U * 1024U;
// At most one log line per second per endpoint for dropped samples; counts are exact.
constexpr std::chrono::seconds kDropLogInterval{1};


template <class T>
std::string ToText(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// Rate-limits a warning while keeping the exact count in the message.
class DropLog {
 public:
  void Warn(const std::string& topic, std::uint64_t total, const std::string& why) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (now - last_ < kDropLogInterval) return;
    last_ = now;
    spdlog::warn("dropped sample on {} ({} dropped so far): {}", topic, total, why);
  }

 private:
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

namespace detail {

/// The participant and everything shared by its endpoints. Endpoints hold a shared_ptr to
/// it, so the participant is deleted only after its last endpoint.
struct NodeImpl : public fdds::DomainParticipantListener {
  std::string name;
  int domain_id = 0;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;

  std::mutex entities_mutex;  // guards topics and registered types
  std::map<std::string, std::pair<fdds::Topic*, int>> topics;  // DDS name -> (topic, users)

  std::mutex counters_mutex;
  std::map<std::string, std::unique_ptr<Counter>> counters;

  mutable std::mutex graph_mutex;
  std::map<std::string, DiscoveredParticipant> participants;
  std::map<std::string, DiscoveredEndpoint> endpoints;
  std::map<std::string, types::DynamicType_ptr> discovered_types;

  ~NodeImpl() override {
    if (participant == nullptr) return;
    participant->set_listener(nullptr);
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  Counter& GetCounter(const std::string& counter_name) {
    std::lock_guard<std::mutex> lock(counters_mutex);
    auto& slot = counters[counter_name];
    if (!slot) slot = std::make_unique<Counter>(0);
    return *slot;
  }

  /// Registers the type (once) and returns the topic, creating it on first use. @p registered
  /// receives the type support the participant actually holds for that type name: the first
  /// one registered, which may be typed while @p type is raw or the other way round.
  fdds::Topic* AcquireTopic(const std::string& dds_topic, fdds::TypeSupport& type, fdds::TypeSupport& registered) {
    std::lock_guard<std::mutex> lock(entities_mutex);
    auto found = topics.find(dds_topic);
    if (found != topics.end()) {
      if (found->second.first->get_type_name() != type.get_type_name()) {
        throw DdsError("topic " + dds_topic + " already has type " + found->second.first->get_type_name() +
                       " in this process, not " + type.get_type_name());
      }
      ++found->second.second;
      registered = participant->find_type(type.get_type_name());
      return found->second.first;
    }
    if (participant->find_type(type.get_type_name()).empty() &&
        type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register type " + type.get_type_name());
    }
    registered = participant->find_type(type.get_type_name());
    fdds::Topic* topic = participant->create_topic(dds_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw DdsError("cannot create topic " + dds_topic + " of type " + type.get_type_name());
    topics[dds_topic] = {topic, 1};
    return topic;
  }

  void ReleaseTopic(fdds::Topic* topic) {
    std::lock_guard<std::mutex> lock(entities_mutex);
    auto found = topics.find(topic->get_name());
    if (found == topics.end()) return;
    if (--found->second.second == 0) {
      participant->delete_topic(topic);
      topics.erase(found);
    }
  }

  // --- discovery graph ---------------------------------------------------------------

  void on_participant_discovery(fdds::DomainParticipant*, rtps::ParticipantDiscoveryInfo&& info) override {
    const std::string prefix = ToText(info.info.m_guid.guidPrefix);
    std::lock_guard<std::mutex> lock(graph_mutex);
    switch (info.status) {
      case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
      case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT:
        participants[prefix] = {prefix, info.info.m_participantName.to_string()};
        break;
      default:  // removed, dropped or ignored: forget it and its endpoints
        participants.erase(prefix);
        for (auto it = endpoints.begin(); it != endpoints.end();) {
          it = it->second.participant == prefix ? endpoints.erase(it) : std::next(it);
        }
        break;
    }
  }

  template <class ProxyData>
  void RecordEndpoint(const ProxyData& data, bool is_writer, bool removed) {
    const std::string guid = ToText(data.guid());
    std::lock_guard<std::mutex> lock(graph_mutex);
    if (removed) {
      endpoints.erase(guid);
      return;
    }
    DiscoveredEndpoint endpoint;
    endpoint.guid = guid;
    endpoint.participant = ToText(data.guid().guidPrefix);
    endpoint.dds_topic = data.topicName().to_string();
    endpoint.dds_type = data.typeName().to_string();
    endpoint.is_writer = is_writer;
    endpoint.reliable = data.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
    endpoint.transient_local = data.m_qos.m_durability.kind != fdds::VOLATILE_DURABILITY_QOS;
    endpoint.has_type_information = data.has_type_information() && data.type_information().assigned();
    endpoint.has_type_object = data.has_type();
    endpoints[guid] = endpoint;
    if (is_writer && endpoint.has_type_object && discovered_types.count(endpoint.dds_type) == 0) {
      auto* factory = types::TypeObjectFactory::get_instance();
      const types::TypeIdentifier* identifier = data.has_type_id() ? &data.type_id().m_type_identifier : nullptr;
      types::DynamicType_ptr dynamic;
      if (identifier != nullptr) {
        dynamic = factory->build_dynamic_type(endpoint.dds_type, identifier, &data.type().m_type_object);
      }
      discovered_types[endpoint.dds_type] = dynamic;
    }
  }

  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    const bool removed = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    RecordEndpoint(info.info, true, removed);
  }

  void on_subscriber_discovery(fdds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    const bool removed = info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER;
    RecordEndpoint(info.info, false, removed);
  }
};

namespace {

bool IsRaw(const fdds::TypeSupport& type) { return dynamic_cast<const RawPubSubType*>(type.get()) != nullptr; }

/// One participant holds one type support per type name. When a raw (bytes) endpoint meets a
/// typed one of the same type name — the recorder recording its own heartbeat, say — the
/// typed support is the one registered and the raw side converts through it.
std::string MixedTypesError(const std::string& topic, const fdds::TypeSupport& type) {
  return "topic " + topic + ": type " + type.get_type_name() +
         " is already read or written as raw bytes in this process; create typed endpoints of a type "
         "before raw ones";
}

fdds::TypeSupport MakeTypeSupport(std::type_index cpp_type, const std::string& dds_type_name) {
  if (cpp_type == std::type_index(typeid(RawMessage))) {
    if (dds_type_name.empty()) throw std::invalid_argument("a raw endpoint needs a DDS type name");
    return fdds::TypeSupport(new RawPubSubType(dds_type_name));
  }
  const TypeRegistry& registry = TypeRegistry::Instance();
  const RegisteredType* type = registry.FindByCppType(cpp_type);
  if (type == nullptr) {
    throw std::invalid_argument(std::string("type ") + cpp_type.name() + " is not an IDL type of this build");
  }
  return fdds::TypeSupport(registry.MakeTypeSupport(*type).release());
}

class FastDdsWriter final : public WriterEndpoint, public fdds::DataWriterListener {
 public:
  FastDdsWriter(std::shared_ptr<NodeImpl> node, fdds::TypeSupport type, const std::string& ros_topic,
                const TopicQos& qos)
      : node_(std::move(node)), type_(std::move(type)), ros_topic_(ros_topic) {
    fdds::TypeSupport registered;
    topic_ = node_->AcquireTopic(ToDdsTopicName(ros_topic), type_, registered);
    if (IsRaw(type_) != IsRaw(registered)) {
      if (!IsRaw(type_)) {
        node_->ReleaseTopic(topic_);
        throw DdsError(MixedTypesError(ros_topic, type_));
      }
      adapter_ = registered;  // raw bytes in, typed samples out
      adapter_sample_ = adapter_->createData();
    }
    bool from_profile = false;
    const fdds::DataWriterQos writer_qos = detail::ToWriterQos(qos, *node_->publisher, &from_profile);
    writer_ = node_->publisher->create_datawriter(topic_, writer_qos, this, fdds::StatusMask::offered_deadline_missed());
    if (writer_ == nullptr) {
      node_->ReleaseTopic(topic_);
      throw DdsError("cannot create a writer on " + ros_topic + " (" + qos.Describe() + ")");
    }
    published_ = &node_->GetCounter(ros_topic + " published");
    failed_ = &node_->GetCounter(ros_topic + " publish_failed");
    deadline_missed_ = &node_->GetCounter(ros_topic + " deadline_missed");
    spdlog::debug("writer {} [{}] qos {}{}", ros_topic, type_.get_type_name(), qos.Describe(),
                  from_profile ? " (XML profile)" : "");
  }

  ~FastDdsWriter() override {
    node_->publisher->delete_datawriter(writer_);
    node_->ReleaseTopic(topic_);
    if (adapter_sample_ != nullptr) adapter_->deleteData(adapter_sample_);
  }

  bool Write(const void* sample) override {
    if (adapter_) {
      std::lock_guard<std::mutex> lock(adapter_mutex_);
      const auto& bytes = static_cast<const RawMessage*>(sample)->bytes;
      rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
      std::copy(bytes.begin(), bytes.end(), payload.data);
      payload.length = static_cast<std::uint32_t>(bytes.size());
      if (!adapter_->deserialize(&payload, adapter_sample_) || !writer_->write(adapter_sample_)) {
        failed_->fetch_add(1, std::memory_order_relaxed);
        return false;
      }
      published_->fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    if (writer_->write(const_cast<void*>(sample))) {
      published_->fetch_add(1, std::memory_order_relaxed);
      return true;
    }
    failed_->fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  int MatchedReaders() const override {
    fdds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }

  void on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus& status) override {
    deadline_missed_->fetch_add(static_cast<std::uint64_t>(status.total_count_change), std::memory_order_relaxed);
    spdlog::warn("{}: offered deadline missed ({} in total)", ros_topic_, status.total_count);
  }

 private:
  std::shared_ptr<NodeImpl> node_;
  fdds::TypeSupport type_;
  fdds::TypeSupport adapter_;  // set when raw bytes are written through a typed support
  void* adapter_sample_ = nullptr;
  std::mutex adapter_mutex_;
  std::string ros_topic_;
  fdds::Topic* topic_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  Counter* published_ = nullptr;
  Counter* failed_ = nullptr;
  Counter* deadline_missed_ = nullptr;
};

class FastDdsReader final : public ReaderEndpoint, public fdds::DataReaderListener {
 public:
  FastDdsReader(std::shared_ptr<NodeImpl> node, fdds::TypeSupport type, const std::string& ros_topic,
                const TopicQos& qos, std::function<void(const void*, const MessageInfo&)> callback)
      : node_(std::move(node)), type_(std::move(type)), ros_topic_(ros_topic), callback_(std::move(callback)) {
    received_ = &node_->GetCounter(ros_topic + " received");
    dropped_ = &node_->GetCounter(ros_topic + " dropped_invalid");
    lost_ = &node_->GetCounter(ros_topic + " lost");
    deadline_missed_ = &node_->GetCounter(ros_topic + " deadline_missed");
    fdds::TypeSupport registered;
    topic_ = node_->AcquireTopic(ToDdsTopicName(ros_topic), type_, registered);
    if (IsRaw(type_) != IsRaw(registered)) {
      if (!IsRaw(type_)) {
        node_->ReleaseTopic(topic_);
        throw DdsError(MixedTypesError(ros_topic, type_));
      }
      adapter_ = registered;  // typed samples in, raw bytes out
    }
    sample_ = SampleType()->createData();
    bool from_profile = false;
    const fdds::DataReaderQos reader_qos = detail::ToReaderQos(qos, *node_->subscriber, &from_profile);
    const fdds::StatusMask mask = fdds::StatusMask::data_available() << fdds::StatusMask::sample_lost()
                                  << fdds::StatusMask::requested_deadline_missed();
    reader_ = node_->subscriber->create_datareader(topic_, reader_qos, this, mask);
    if (reader_ == nullptr) {
      node_->ReleaseTopic(topic_);
      SampleType()->deleteData(sample_);
      throw DdsError("cannot create a reader on " + ros_topic + " (" + qos.Describe() + ")");
    }
    spdlog::debug("reader {} [{}] qos {}{}", ros_topic, type_.get_type_name(), qos.Describe(),
                  from_profile ? " (XML profile)" : "");
  }

  ~FastDdsReader() override {
    // Detach first: after this no callback runs, so the sample buffer can go.
    reader_->set_listener(nullptr);
    node_->subscriber->delete_datareader(reader_);
    node_->ReleaseTopic(topic_);
    SampleType()->deleteData(sample_);
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::uint64_t count = received_->fetch_add(1, std::memory_order_relaxed) + 1;
      (void)count;
      MessageInfo message_info;
      message_info.source_timestamp_ns = info.source_timestamp.to_ns();
      message_info.reception_timestamp_ns = info.reception_timestamp.to_ns();
      try {
        if (adapter_) {
          rtps::SerializedPayload_t payload(adapter_->getSerializedSizeProvider(sample_)());
          if (!adapter_->serialize(sample_, &payload)) throw std::runtime_error("cannot re-serialize the sample");
          raw_.bytes.assign(payload.data, payload.data + payload.length);
          callback_(&raw_, message_info);
        } else {
          callback_(sample_, message_info);
        }
      } catch (const std::exception& error) {
        const std::uint64_t total = dropped_->fetch_add(1, std::memory_order_relaxed) + 1;
        drop_log_.Warn(ros_topic_, total, error.what());
      }
    }
  }

  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& status) override {
    lost_->fetch_add(static_cast<std::uint64_t>(status.total_count_change), std::memory_order_relaxed);
  }

  void on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus& status) override {
    deadline_missed_->fetch_add(static_cast<std::uint64_t>(status.total_count_change), std::memory_order_relaxed);
    spdlog::warn("{}: no sample within the deadline ({} misses in total)", ros_topic_, status.total_count);
  }

  std::uint64_t received() const override { return received_->load(); }
  std::uint64_t dropped_invalid() const override { return dropped_->load(); }
  std::uint64_t lost() const override { return lost_->load(); }
  std::uint64_t deadline_missed() const override { return deadline_missed_->load(); }
  int MatchedWriters() const override {
    fdds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }

 private:
  fdds::TypeSupport& SampleType() { return adapter_ ? adapter_ : type_; }

  std::shared_ptr<NodeImpl> node_;
  fdds::TypeSupport type_;
  fdds::TypeSupport adapter_;  // set when a raw reader receives through a typed support
  RawMessage raw_;             // the re-serialized sample handed to a raw callback
  std::string ros_topic_;
  std::function<void(const void*, const MessageInfo&)> callback_;
  void* sample_ = nullptr;
  fdds::Topic* topic_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  Counter* received_ = nullptr;
  Counter* dropped_ = nullptr;
  Counter* lost_ = nullptr;
  Counter* deadline_missed_ = nullptr;
  DropLog drop_log_;
};

fdds::DomainParticipantQos MakeParticipantQos(const std::string& name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("svr_participant", qos) == ReturnCode_t::RETCODE_OK) {
    spdlog::debug("participant QoS from XML profile svr_participant");
  } else {
    qos = factory->get_default_participant_qos();
    qos.transport().use_builtin_transports = false;
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(kShmSegmentBytes);
    shm->max_message_size(kShmMaxMessageBytes);
    qos.transport().user_transports.push_back(shm);
    qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  qos.name(name);
  return qos;
}

}  // namespace
}  // namespace detail

Subscription::Subscription(std::unique_ptr<detail::ReaderEndpoint> endpoint) : endpoint_(std::move(endpoint)) {}
Subscription::~Subscription() = default;
std::uint64_t Subscription::received() const { return endpoint_->received(); }
std::uint64_t Subscription::dropped_invalid() const { return endpoint_->dropped_invalid(); }
std::uint64_t Subscription::lost() const { return endpoint_->lost(); }
std::uint64_t Subscription::deadline_missed() const { return endpoint_->deadline_missed(); }
int Subscription::MatchedWriters() const { return endpoint_->MatchedWriters(); }

namespace detail {

/// Heartbeat and sim-clock plumbing live outside NodeImpl so that they can use the
/// public endpoint API like any service would.
struct NodeExtras {
  std::unique_ptr<Publisher<svr_msgs::msg::Heartbeat>> heartbeat_writer;
  std::unique_ptr<Subscription> clock_reader;
  std::atomic<std::int64_t> sim_time_ns{0};
  bool use_sim_time = false;
  // Wakes SleepUntil on every /clock sample.
  mutable std::mutex clock_mutex;
  mutable std::condition_variable clock_advanced;

  std::mutex mutex;
  std::condition_variable wake;
  bool stopping = false;
  Health health = Health::kStarting;
  std::string health_message;
  std::thread heartbeat_thread;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

}  // namespace detail

Node::Node(NodeOptions options) : impl_(std::make_shared<detail::NodeImpl>()) {
  if (options.name.empty()) throw std::invalid_argument("NodeOptions.name must not be empty");
  impl_->name = options.name;
  impl_->domain_id = options.domain_id.value_or(DomainIdFromEnvironment());
  if (impl_->domain_id < 0 || impl_->domain_id > kMaxDomainId) {
    throw std::invalid_argument("domain id " + std::to_string(impl_->domain_id) + " outside [0, " +
                                std::to_string(kMaxDomainId) + "]");
  }
  TypeRegistry::Instance();  // type objects registered (and aliased) before any type is
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  factory->load_profiles();
  const fdds::StatusMask discovery_only = fdds::StatusMask::none();
  impl_->participant = factory->create_participant(impl_->domain_id, detail::MakeParticipantQos(options.name),
                                                   impl_.get(), discovery_only);
  if (impl_->participant == nullptr) {
    throw DdsError("cannot create a DDS participant '" + options.name + "' on domain " +
                   std::to_string(impl_->domain_id) + " (see Fast DDS's log above; check the XML profile)");
  }
  impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw DdsError("cannot create the DDS publisher/subscriber of '" + options.name + "'");
  }

  extras_ = std::make_unique<detail::NodeExtras>();
  detail::NodeExtras* x = extras_.get();
  x->use_sim_time = options.use_sim_time;
  if (options.use_sim_time) {
    x->clock_reader = CreateSubscription<rosgraph_msgs::msg::Clock>(
        topics::kClock, TopicQos::Sensor(1), [x](const rosgraph_msgs::msg::Clock& clock, const MessageInfo&) {
          const std::int64_t ns = static_cast<std::int64_t>(clock.clock().sec()) * 1'000'000'000LL +
                                  static_cast<std::int64_t>(clock.clock().nanosec());
          {
            std::lock_guard<std::mutex> lock(x->clock_mutex);
            x->sim_time_ns.store(ns, std::memory_order_relaxed);
          }
          x->clock_advanced.notify_all();
        });
  }
  if (options.heartbeat_period.count() > 0) {
    x->heartbeat_writer = CreatePublisher<svr_msgs::msg::Heartbeat>(topics::kHeartbeat, TopicQos::State(std::chrono::nanoseconds{0}, 1));
    x->heartbeat_thread = std::thread([this, x, period = options.heartbeat_period] {
      std::uint64_t sequence = 0;
      std::unique_lock<std::mutex> lock(x->mutex);
      while (!x->stopping) {
        svr_msgs::msg::Heartbeat beat;
        const std::int64_t now = Now();
        beat.header().stamp().sec(static_cast<std::int32_t>(now / 1'000'000'000LL));
        beat.header().stamp().nanosec(static_cast<std::uint32_t>(now % 1'000'000'000LL));
        beat.node(impl_->name);
        beat.sequence_number(sequence++);
        beat.state(static_cast<std::uint8_t>(x->health));
        beat.message(x->health_message);
        beat.uptime_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - x->started).count());
        {
          std::lock_guard<std::mutex> counters_lock(impl_->counters_mutex);
          for (const auto& [counter_name, value] : impl_->counters) {
            svr_msgs::msg::Counter counter;
            counter.name(counter_name);
            counter.value(value->load(std::memory_order_relaxed));
            beat.counters().push_back(counter);
          }
        }
        lock.unlock();
        x->heartbeat_writer->Publish(beat);
        lock.lock();
        x->wake.wait_for(lock, period, [x] { return x->stopping; });
      }
    });
  }
  spdlog::debug("node '{}' on domain {}", impl_->name, impl_->domain_id);
}

Node::~Node() {
  {
    std::lock_guard<std::mutex> lock(extras_->mutex);
    extras_->stopping = true;
  }
  extras_->wake.notify_all();
  if (extras_->heartbeat_thread.joinable()) extras_->heartbeat_thread.join();
}

std::unique_ptr<detail::WriterEndpoint> Node::MakeWriter(std::type_index cpp_type, const std::string& dds_type_name,
                                                         const std::string& topic, const TopicQos& qos) {
  return std::make_unique<detail::FastDdsWriter>(impl_, detail::MakeTypeSupport(cpp_type, dds_type_name), topic, qos);
}

std::unique_ptr<detail::ReaderEndpoint> Node::MakeReader(std::type_index cpp_type, const std::string& dds_type_name,
                                                         const std::string& topic, const TopicQos& qos,
                                                         std::function<void(const void*, const MessageInfo&)> callback) {
  return std::make_unique<detail::FastDdsReader>(impl_, detail::MakeTypeSupport(cpp_type, dds_type_name), topic, qos,
                                                 std::move(callback));
}

std::unique_ptr<Publisher<RawMessage>> Node::CreateRawPublisher(const std::string& topic,
                                                                const std::string& dds_type_name, const TopicQos& qos) {
  return std::make_unique<Publisher<RawMessage>>(MakeWriter(std::type_index(typeid(RawMessage)), dds_type_name, topic, qos));
}

std::unique_ptr<Subscription> Node::CreateRawSubscription(
    const std::string& topic, const std::string& dds_type_name, const TopicQos& qos,
    std::function<void(const RawMessage&, const MessageInfo&)> callback) {
  return std::make_unique<Subscription>(MakeReader(
      std::type_index(typeid(RawMessage)), dds_type_name, topic, qos,
      [callback = std::move(callback)](const void* sample, const MessageInfo& info) {
        callback(*static_cast<const RawMessage*>(sample), info);
      }));
}

Counter& Node::GetCounter(const std::string& counter_name) { return impl_->GetCounter(counter_name); }

void Node::SetHealth(Health health, const std::string& message) {
  std::lock_guard<std::mutex> lock(extras_->mutex);
  extras_->health = health;
  extras_->health_message = message;
}

bool Node::RejectFromTheFuture(const std::string& what, std::int64_t stamp_ns) {
  const std::int64_t now_ns = Now();
  if (!StampFromTheFuture(stamp_ns, now_ns)) return false;
  const std::uint64_t count = GetCounter(what + " from the future").fetch_add(1) + 1;
  if (base::WorthALogLine(count)) {
    spdlog::warn("{} stamped {} ns dropped: {:.3f} s ahead of this node's clock ({} so far)", what, stamp_ns,
                 NsToSeconds(stamp_ns - now_ns), count);
  }
  return true;
}

std::int64_t Node::Now() const {
  return extras_->use_sim_time ? extras_->sim_time_ns.load(std::memory_order_relaxed) : svr::SystemNowNs();
}

bool Node::SleepUntil(std::int64_t time_ns, std::chrono::milliseconds max_wall_wait) const {
  if (!extras_->use_sim_time) {
    const std::int64_t wait_ns = std::min<std::int64_t>(time_ns - svr::SystemNowNs(),
                                                        std::chrono::nanoseconds(max_wall_wait).count());
    if (wait_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait_ns));
    return svr::SystemNowNs() >= time_ns;
  }
  std::unique_lock<std::mutex> lock(extras_->clock_mutex);
  return extras_->clock_advanced.wait_for(
      lock, max_wall_wait, [&] { return extras_->sim_time_ns.load(std::memory_order_relaxed) >= time_ns; });
}

const std::string& Node::name() const { return impl_->name; }
int Node::domain_id() const { return impl_->domain_id; }

GraphSnapshot Node::Graph() const {
  GraphSnapshot snapshot;
  std::lock_guard<std::mutex> lock(impl_->graph_mutex);
  for (const auto& [prefix, participant] : impl_->participants) snapshot.participants.push_back(participant);
  for (const auto& [guid, endpoint] : impl_->endpoints) snapshot.endpoints.push_back(endpoint);
  return snapshot;
}

types::DynamicType_ptr Node::DiscoveredType(const std::string& dds_type_name) const {
  std::lock_guard<std::mutex> lock(impl_->graph_mutex);
  auto found = impl_->discovered_types.find(dds_type_name);
  return found == impl_->discovered_types.end() ? types::DynamicType_ptr() : found->second;
}

fdds::DomainParticipant& Node::participant() { return *impl_->participant; }

std::string GraphSnapshot::ParticipantName(const std::string& guid_prefix) const {
  for (const auto& participant : participants) {
    if (participant.guid_prefix == guid_prefix) return participant.name;
  }
  return guid_prefix;
}

}  // namespace svr::dds
