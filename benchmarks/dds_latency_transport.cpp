#include "dds_latency_transport.h"

#include <time.h>

#include <cstring>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "svr/dds/node.h"
#include "svr/dds/qos.h"
#include "svr/dds/topic_names.h"

namespace svr::bench {

namespace fdds = eprosima::fastdds::dds;
using sensor_msgs::msg::PointCloud2;

namespace {

// The wrapper's participant transports (common/dds/src/node.cpp), repeated for the bare side.
constexpr std::uint32_t kShmSegmentBytes = 16U * 1024U * 1024U;
constexpr std::uint32_t kShmMaxMessageBytes = 4U * 1024U * 1024U;
// The wrapper's endpoint QoS for TopicQos::Sensor().WithReliable() (common/dds/src/qos.cpp).
constexpr int kDepth = 5;
constexpr std::int32_t kHeartbeatPeriodNs = 100'000'000;
// Tag layout at the start of PointCloud2::data: 8-byte sequence number, phase, burst index.
constexpr std::size_t kTagBytes = 10;
constexpr std::uint32_t kPointStep = 16;  // x, y, z, intensity as float32

svr::dds::TopicQos WrapperQos() { return svr::dds::TopicQos::Sensor(kDepth).WithReliable(); }

/// A node as a service would create it: default heartbeat, system clock.
svr::dds::NodeOptions WrapperNodeOptions(const std::string& name, int domain) {
  svr::dds::NodeOptions options;
  options.name = name;
  options.domain_id = domain;
  return options;
}

// ---- (a) the wrapper ------------------------------------------------------------------

class WrapperWriter final : public CloudWriter {
 public:
  WrapperWriter(int domain, const std::string& ros_topic)
      : node_(WrapperNodeOptions("svr_bench_dds_pub", domain)),
        publisher_(node_.CreatePublisher<PointCloud2>(ros_topic, WrapperQos())) {}

  int MatchedReaders() const override { return publisher_->MatchedReaders(); }
  bool Write(const PointCloud2& cloud) override { return publisher_->Publish(cloud); }

 private:
  svr::dds::Node node_;
  std::unique_ptr<svr::dds::Publisher<PointCloud2>> publisher_;
};

class WrapperReader final : public CloudReader {
 public:
  WrapperReader(int domain, const std::string& ros_topic, CloudCallback callback)
      : node_(WrapperNodeOptions("svr_bench_dds_sub", domain)),
        subscription_(node_.CreateSubscription<PointCloud2>(
            ros_topic, WrapperQos(),
            [callback = std::move(callback)](const PointCloud2& cloud, const svr::dds::MessageInfo&) {
              const std::int64_t receive_ns = MonotonicNowNs();
              callback(cloud, receive_ns);
            })) {}

  int MatchedWriters() const override { return subscription_->MatchedWriters(); }

 private:
  svr::dds::Node node_;
  std::unique_ptr<svr::dds::Subscription> subscription_;
};

// ---- (b) bare Fast DDS 2.9 ------------------------------------------------------------

/// Participant with the wrapper's transports, the PointCloud2 type and one topic.
class BareParticipant {
 public:
  BareParticipant(int domain, const std::string& name, const std::string& ros_topic)
      : type_(new sensor_msgs::msg::PointCloud2PubSubType()) {
    fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
    qos.name(name);
    qos.transport().use_builtin_transports = false;
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(kShmSegmentBytes);
    shm->max_message_size(kShmMaxMessageBytes);
    qos.transport().user_transports.push_back(shm);
    qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (participant_ == nullptr) {
      throw std::runtime_error("bare Fast DDS: cannot create a participant on domain " + std::to_string(domain));
    }
    if (type_.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      Release();
      throw std::runtime_error("bare Fast DDS: cannot register type " + type_.get_type_name());
    }
    topic_ = participant_->create_topic(svr::dds::ToDdsTopicName(ros_topic), type_.get_type_name(),
                                        fdds::TOPIC_QOS_DEFAULT);
    if (topic_ == nullptr) {
      Release();
      throw std::runtime_error("bare Fast DDS: cannot create topic for " + ros_topic);
    }
  }
  ~BareParticipant() { Release(); }
  BareParticipant(const BareParticipant&) = delete;
  BareParticipant& operator=(const BareParticipant&) = delete;

  fdds::DomainParticipant* participant() const { return participant_; }
  fdds::Topic* topic() const { return topic_; }

 private:
  void Release() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  fdds::TypeSupport type_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* topic_ = nullptr;
};

template <class EndpointQos>
void ApplyBenchQos(EndpointQos& qos) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = kDepth;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
}

class BareWriter final : public CloudWriter {
 public:
  BareWriter(int domain, const std::string& ros_topic) : dds_(domain, "svr_bench_bare_pub", ros_topic) {
    publisher_ = dds_.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (publisher_ == nullptr) throw std::runtime_error("bare Fast DDS: cannot create a publisher");
    fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
    ApplyBenchQos(qos);
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kHeartbeatPeriodNs);
    writer_ = publisher_->create_datawriter(dds_.topic(), qos);
    if (writer_ == nullptr) throw std::runtime_error("bare Fast DDS: cannot create a writer on " + ros_topic);
  }

  int MatchedReaders() const override {
    fdds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }

  bool Write(const PointCloud2& cloud) override {
    return writer_->write(const_cast<PointCloud2*>(&cloud));  // Fast DDS 2.9 takes void*, does not modify it
  }

 private:
  BareParticipant dds_;  // deletes the writer and publisher with the participant
  fdds::Publisher* publisher_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
};

class BareReader final : public CloudReader, public fdds::DataReaderListener {
 public:
  BareReader(int domain, const std::string& ros_topic, CloudCallback callback)
      : callback_(std::move(callback)), dds_(domain, "svr_bench_bare_sub", ros_topic) {
    subscriber_ = dds_.participant()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw std::runtime_error("bare Fast DDS: cannot create a subscriber");
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
    ApplyBenchQos(qos);
    reader_ = subscriber_->create_datareader(dds_.topic(), qos, this, fdds::StatusMask::data_available());
    if (reader_ == nullptr) throw std::runtime_error("bare Fast DDS: cannot create a reader on " + ros_topic);
  }

  ~BareReader() override { reader_->set_listener(nullptr); }  // no callback after this

  int MatchedWriters() const override {
    fdds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t receive_ns = MonotonicNowNs();
      callback_(sample_, receive_ns);
    }
  }

 private:
  CloudCallback callback_;
  PointCloud2 sample_;
  BareParticipant dds_;  // destroyed before sample_ and callback_: no callback can see them gone
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

}  // namespace

const char* ImplName(Impl impl) { return impl == Impl::kWrapper ? "wrapper" : "bare"; }

Impl ParseImpl(const std::string& name) {
  if (name == "wrapper") return Impl::kWrapper;
  if (name == "bare") return Impl::kBare;
  throw std::invalid_argument("unknown implementation '" + name + "' (expected wrapper or bare)");
}

std::int64_t MonotonicNowNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000LL + now.tv_nsec;
}

std::size_t SerializedSize(const PointCloud2& cloud) {
  sensor_msgs::msg::PointCloud2PubSubType type;
  auto& mutable_cloud = const_cast<PointCloud2&>(cloud);  // the provider API takes void*; it only reads
  return type.getSerializedSizeProvider(&mutable_cloud)();
}

PointCloud2 MakeCloud(std::size_t serialized_bytes) {
  PointCloud2 cloud;
  cloud.header().frame_id("bench_lidar");
  cloud.height(1);
  const char* names[] = {"x", "y", "z", "intensity"};
  for (std::uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::msg::PointField field;
    field.name(names[i]);
    field.offset(4 * i);
    field.datatype(7);  // PointField::FLOAT32
    field.count(1);
    cloud.fields().push_back(field);
  }
  cloud.is_bigendian(false);
  cloud.point_step(kPointStep);
  cloud.is_dense(true);
  const std::size_t fixed = SerializedSize(cloud);  // everything but the data bytes
  if (serialized_bytes < fixed + kTagBytes) {
    throw std::invalid_argument("a PointCloud2 sample cannot be " + std::to_string(serialized_bytes) +
                                " bytes: the fixed part alone is " + std::to_string(fixed) + " bytes, plus " +
                                std::to_string(kTagBytes) + " for the benchmark tag");
  }
  const std::size_t data_bytes = serialized_bytes - fixed;
  cloud.data().assign(data_bytes, 0x5a);
  // Whole points only in width; a few trailing bytes (fewer than point_step) pad to the size.
  cloud.width(static_cast<std::uint32_t>(data_bytes / kPointStep));
  cloud.row_step(cloud.width() * kPointStep);
  const std::size_t actual = SerializedSize(cloud);
  if (actual != serialized_bytes) {
    throw std::invalid_argument("PointCloud2 sized for " + std::to_string(serialized_bytes) +
                                " serialized bytes came out at " + std::to_string(actual));
  }
  return cloud;
}

void Tag(PointCloud2& cloud, const SampleTag& tag) {
  std::memcpy(cloud.data().data(), &tag.sequence, sizeof tag.sequence);
  cloud.data()[sizeof tag.sequence] = static_cast<std::uint8_t>(tag.phase);
  cloud.data()[sizeof tag.sequence + 1] = tag.burst;
  cloud.header().stamp().sec(static_cast<std::int32_t>(tag.send_ns / 1'000'000'000LL));
  cloud.header().stamp().nanosec(static_cast<std::uint32_t>(tag.send_ns % 1'000'000'000LL));
}

SampleTag ReadTag(const PointCloud2& cloud) {
  SampleTag tag;
  if (cloud.data().size() < kTagBytes) return tag;  // not ours; phase stays latency, sequence 0
  std::memcpy(&tag.sequence, cloud.data().data(), sizeof tag.sequence);
  tag.phase = static_cast<Phase>(cloud.data()[sizeof tag.sequence]);
  tag.burst = cloud.data()[sizeof tag.sequence + 1];
  tag.send_ns = static_cast<std::int64_t>(cloud.header().stamp().sec()) * 1'000'000'000LL +
                static_cast<std::int64_t>(cloud.header().stamp().nanosec());
  return tag;
}

std::unique_ptr<CloudWriter> MakeCloudWriter(Impl impl, int domain, const std::string& ros_topic) {
  if (impl == Impl::kWrapper) return std::make_unique<WrapperWriter>(domain, ros_topic);
  return std::make_unique<BareWriter>(domain, ros_topic);
}

std::unique_ptr<CloudReader> MakeCloudReader(Impl impl, int domain, const std::string& ros_topic,
                                             CloudCallback callback) {
  if (impl == Impl::kWrapper) return std::make_unique<WrapperReader>(domain, ros_topic, std::move(callback));
  return std::make_unique<BareReader>(domain, ros_topic, std::move(callback));
}

void RouteFastDdsLogToStderr() {
  auto consumer = std::make_unique<fdds::StdoutErrConsumer>();
  consumer->stderr_threshold(fdds::Log::Kind::Info);
  fdds::Log::ClearConsumers();
  fdds::Log::RegisterConsumer(std::move(consumer));
}

}  // namespace svr::bench
