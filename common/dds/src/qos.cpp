#include <stdexcept>

#include "qos_fastdds.h"

namespace svr::dds {

namespace fdds = eprosima::fastdds::dds;

TopicQos TopicQos::Sensor(int depth) {
  TopicQos qos;
  qos.qos_class = QosClass::kSensor;
  return qos.WithDepth(depth);
}

TopicQos TopicQos::State(std::chrono::nanoseconds deadline, int depth) {
  TopicQos qos;
  qos.qos_class = QosClass::kState;
  qos.reliable = true;
  return qos.WithDepth(depth).WithDeadline(deadline);
}

TopicQos TopicQos::Static(int depth) {
  TopicQos qos;
  qos.qos_class = QosClass::kStatic;
  qos.reliable = true;
  qos.transient_local = true;
  return qos.WithDepth(depth);
}

TopicQos TopicQos::WithReliable(bool value) const {
  TopicQos copy = *this;
  copy.reliable = value;
  return copy;
}

TopicQos TopicQos::WithDepth(int value) const {
  if (value < 1) throw std::invalid_argument("TopicQos depth must be >= 1, got " + std::to_string(value));
  TopicQos copy = *this;
  copy.depth = value;
  return copy;
}

TopicQos TopicQos::WithDeadline(std::chrono::nanoseconds value) const {
  if (value.count() < 0) throw std::invalid_argument("TopicQos deadline must be >= 0");
  TopicQos copy = *this;
  copy.deadline = value;
  return copy;
}

std::string TopicQos::ClassName() const {
  switch (qos_class) {
    case QosClass::kSensor: return "sensor";
    case QosClass::kState: return "state";
    case QosClass::kStatic: return "static";
  }
  return "unknown";
}

std::string TopicQos::Describe() const {
  std::string text = reliable ? "reliable" : "best_effort";
  text += transient_local ? " transient_local" : " volatile";
  text += " keep_last(" + std::to_string(depth) + ")";
  if (deadline.count() > 0) {
    text += " deadline " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(deadline).count()) + "ms";
  }
  return text;
}

namespace detail {
namespace {

template <class EndpointQos>
void ApplyCommon(const TopicQos& qos, EndpointQos& out) {
  out.reliability().kind = qos.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  out.durability().kind = qos.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  out.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  out.history().depth = qos.depth;
  if (qos.deadline.count() > 0) {
    out.deadline().period = eprosima::fastrtps::Duration_t(static_cast<double>(qos.deadline.count()) * 1e-9);
  }
  // Unbounded sequences (PointCloud2, Image) need reallocation; data sharing is ruled out
  // for them anyway (Fast DDS needs bounded types for it), so keep Fast DDS's default
  // memory policy explicitly.
  out.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  out.data_sharing().off();
}

}  // namespace

fdds::DataWriterQos ToWriterQos(const TopicQos& qos, fdds::Publisher& publisher, bool* from_profile) {
  fdds::DataWriterQos out = fdds::DATAWRITER_QOS_DEFAULT;
  const std::string profile = "svr_" + qos.ClassName() + "_writer";
  const bool found = publisher.get_datawriter_qos_from_profile(profile, out) == ReturnCode_t::RETCODE_OK;
  if (from_profile != nullptr) *from_profile = found;
  if (found) return out;
  out = publisher.get_default_datawriter_qos();
  ApplyCommon(qos, out);
  // Reliable writers announce often enough that a lost fragment of a 50 Hz stream is
  // repaired within a couple of periods (Fast DDS's default heartbeat is 3 s).
  if (qos.reliable) {
    out.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  }
  return out;
}

fdds::DataReaderQos ToReaderQos(const TopicQos& qos, fdds::Subscriber& subscriber, bool* from_profile) {
  fdds::DataReaderQos out = fdds::DATAREADER_QOS_DEFAULT;
  const std::string profile = "svr_" + qos.ClassName() + "_reader";
  const bool found = subscriber.get_datareader_qos_from_profile(profile, out) == ReturnCode_t::RETCODE_OK;
  if (from_profile != nullptr) *from_profile = found;
  if (found) return out;
  out = subscriber.get_default_datareader_qos();
  ApplyCommon(qos, out);
  return out;
}

}  // namespace detail
}  // namespace svr::dds
