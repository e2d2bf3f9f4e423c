// The two transports the DDS benchmark compares, behind one small interface:
//   kWrapper  svr::dds::Node + CreatePublisher / CreateSubscription (common/dds)
//   kBare     Fast DDS 2.9 DomainParticipant / DataWriter / DataReader used directly, with the
//             participant transports and endpoint QoS the wrapper sets (node.cpp, qos.cpp),
//             so that a difference between the two is the wrapper's own cost.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "sensor_msgs/msg/PointCloud2.h"

namespace svr::bench {

enum class Impl { kWrapper, kBare };

/// "wrapper" or "bare".
const char* ImplName(Impl impl);
/// @throws std::invalid_argument unless @p name is "wrapper" or "bare".
Impl ParseImpl(const std::string& name);

/// Which measurement a sample belongs to; carried in the sample's payload.
enum class Phase : std::uint8_t { kLatency = 'L', kBurst = 'B' };  ///< paced, back-to-back

/// What the subscriber reads back from a received sample.
struct SampleTag {
  std::uint64_t sequence = 0;  ///< per phase (and per burst), from 0
  Phase phase = Phase::kLatency;
  std::uint8_t burst = 0;  ///< which back-to-back burst of the run
  std::int64_t send_ns = 0;  ///< CLOCK_MONOTONIC at the publisher, from header.stamp
};

/// CLOCK_MONOTONIC in nanoseconds: one clock for every process of the machine.
std::int64_t MonotonicNowNs();

/// A PointCloud2 (x, y, z, intensity float32 fields) whose data field is sized so that the
/// serialized sample, 4-byte encapsulation included, is exactly @p serialized_bytes.
/// @throws std::invalid_argument if @p serialized_bytes is too small for the fixed part plus
///         the 10-byte tag, or the size cannot be met exactly.
sensor_msgs::msg::PointCloud2 MakeCloud(std::size_t serialized_bytes);

/// The serialized size of @p cloud (encapsulation included), as Fast DDS writes it.
std::size_t SerializedSize(const sensor_msgs::msg::PointCloud2& cloud);

/// Stamps @p cloud for sending: header.stamp = @p tag.send_ns, the rest of @p tag in data[0..9].
void Tag(sensor_msgs::msg::PointCloud2& cloud, const SampleTag& tag);
/// Reads what Tag() wrote.
SampleTag ReadTag(const sensor_msgs::msg::PointCloud2& cloud);

/// Publishing side of one benchmark topic.
class CloudWriter {
 public:
  virtual ~CloudWriter() = default;
  virtual int MatchedReaders() const = 0;
  /// False if the middleware refused the sample.
  virtual bool Write(const sensor_msgs::msg::PointCloud2& cloud) = 0;
};

/// Called on a middleware thread for every received sample with CLOCK_MONOTONIC taken as the
/// first thing after the sample is available (deserialized) to user code.
using CloudCallback = std::function<void(const sensor_msgs::msg::PointCloud2&, std::int64_t receive_ns)>;

/// Subscribing side of one benchmark topic; the callback runs until it is destroyed.
class CloudReader {
 public:
  virtual ~CloudReader() = default;
  virtual int MatchedWriters() const = 0;
};

/// Participant (or Node) plus one writer on @p ros_topic; reliable, volatile, keep-last 5.
/// @throws std::runtime_error (DdsError for the wrapper) if an entity cannot be created.
std::unique_ptr<CloudWriter> MakeCloudWriter(Impl impl, int domain, const std::string& ros_topic);
/// Participant (or Node) plus one reader on @p ros_topic; same QoS as the writer.
std::unique_ptr<CloudReader> MakeCloudReader(Impl impl, int domain, const std::string& ros_topic,
                                             CloudCallback callback);

/// Sends Fast DDS's own log to stderr, so stdout carries only the benchmark's table.
void RouteFastDdsLogToStderr();

}  // namespace svr::bench
