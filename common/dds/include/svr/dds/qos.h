#pragma once

#include <chrono>
#include <string>

namespace svr::dds {

/// The three QoS classes of DESIGN.md ("QoS classes"). Each maps to Fast DDS QoS in one
/// place (qos.cpp) and can be replaced without a rebuild by an XML profile named
/// "svr_<class>_writer" / "svr_<class>_reader" (class = sensor, state, static) in the file
/// FASTRTPS_DEFAULT_PROFILES_FILE names.
enum class QosClass {
  kSensor,  ///< best effort, keep last (small depth): a late sample is worth less than a new one
  kState,   ///< reliable, keep last, with a deadline: loss of the stream is detected
  kStatic,  ///< reliable + transient local: late joiners and restarted processes get it
};

/// QoS of one topic endpoint. Start from a class and adjust, e.g.
/// `TopicQos::Sensor().WithReliable()` for a lossless benchmark stream.
struct TopicQos {
  QosClass qos_class = QosClass::kSensor;
  bool reliable = false;
  bool transient_local = false;
  int depth = 5;  ///< keep-last history depth, >= 1
  /// Maximum expected gap between samples; zero means none. A missed deadline is counted
  /// and logged by the node (DESIGN.md: "loss of a command stream is detected").
  std::chrono::nanoseconds deadline{0};

  static TopicQos Sensor(int depth = 5);
  static TopicQos State(std::chrono::nanoseconds deadline = std::chrono::nanoseconds{0},
                        int depth = 10);
  static TopicQos Static(int depth = 1);

  TopicQos WithReliable(bool value = true) const;
  TopicQos WithDepth(int value) const;
  TopicQos WithDeadline(std::chrono::nanoseconds value) const;

  /// "sensor", "state" or "static": the part of the XML profile names that selects the class.
  std::string ClassName() const;
  /// Human-readable summary, e.g. "reliable volatile keep_last(10) deadline 200ms".
  std::string Describe() const;
};

}  // namespace svr::dds
