#include "topic_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fastrtps/types/DynamicType.h>

#include "svr/base/shutdown.h"
#include "svr/dds/dynamic_printer.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/type_registry.h"

namespace svr::cli {
namespace {

using Clock = std::chrono::steady_clock;

dds::NodeOptions CliNodeOptions(const std::string& purpose) {
  dds::NodeOptions options;
  options.name = "svr_cli_" + purpose;
  options.heartbeat_period = std::chrono::milliseconds{0};  // a tool is not a service
  return options;
}

/// Builtin or tool topics nobody asks about in a topic list.
bool IsHidden(const dds::DiscoveredEndpoint& endpoint) { return endpoint.dds_topic == "ros_discovery_info"; }

std::string DisplayTopic(const std::string& dds_topic) { return dds::ToRosTopicName(dds_topic).value_or(dds_topic); }

std::string DisplayType(const std::string& dds_type) { return dds::RosTypeNameFromDds(dds_type).value_or(dds_type); }

std::string FormatBytes(double bytes) {
  const char* units[] = {"B", "KB", "MB", "GB"};
  int unit = 0;
  while (bytes >= 1000.0 && unit < 3) {
    bytes /= 1000.0;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f %s", bytes, units[unit]);
  return text;
}

/// Waits until a remote writer of @p ros_topic is discovered; returns its DDS type name.
/// @throws std::runtime_error on timeout or if writers disagree on the type.
std::string WaitForWriterType(dds::Node& node, const std::string& ros_topic, std::chrono::milliseconds timeout,
                              ShutdownSignal& shutdown) {
  const std::string dds_topic = dds::ToDdsTopicName(ros_topic);
  const auto deadline = Clock::now() + timeout;
  while (true) {
    std::set<std::string> types;
    for (const auto& endpoint : node.Graph().endpoints) {
      if (endpoint.is_writer && endpoint.dds_topic == dds_topic) types.insert(endpoint.dds_type);
    }
    if (types.size() == 1) return *types.begin();
    if (types.size() > 1) {
      std::string list;
      for (const auto& t : types) list += (list.empty() ? "" : ", ") + t;
      throw std::runtime_error("writers of " + ros_topic + " disagree on its type: " + list);
    }
    if (Clock::now() > deadline) {
      throw std::runtime_error("no writer of " + ros_topic + " seen on domain " + std::to_string(node.domain_id()) +
                               " within " + std::to_string(timeout.count()) + " ms (svr topic list shows what is there)");
    }
    if (shutdown.WaitFor(std::chrono::milliseconds(50))) throw std::runtime_error("interrupted");
  }
}

dds::TopicQos StreamQos(const StreamOptions& options) {
  dds::TopicQos qos = options.transient_local ? dds::TopicQos::Static(1) : dds::TopicQos::Sensor(10);
  return qos.WithReliable(options.reliable);
}

/// Runs until shutdown, the duration elapses, or @p done returns true; calls @p report
/// about once a second, and once at the end if it never did.
template <class Done, class Report>
void RunStream(const StreamOptions& options, ShutdownSignal& shutdown, Done done, Report report) {
  const auto start = Clock::now();
  auto next_report = start + std::chrono::seconds(1);
  bool reported = false;
  while (!done()) {
    if (options.duration_s && Clock::now() - start >= std::chrono::duration<double>(*options.duration_s)) break;
    if (shutdown.WaitFor(std::chrono::milliseconds(20))) break;
    if (Clock::now() >= next_report) {
      report();
      reported = true;
      next_report += std::chrono::seconds(1);
    }
  }
  if (!reported) report();
}

}  // namespace

int TopicList(const GraphOptions& options) {
  dds::Node node(CliNodeOptions("topic_list"));
  std::this_thread::sleep_for(options.discovery_wait);
  struct Row {
    std::set<std::string> types;
    int writers = 0;
    int readers = 0;
  };
  std::map<std::string, Row> rows;
  for (const auto& endpoint : node.Graph().endpoints) {
    if (IsHidden(endpoint)) continue;
    Row& row = rows[endpoint.dds_topic];
    row.types.insert(endpoint.dds_type);
    (endpoint.is_writer ? row.writers : row.readers) += 1;
  }
  std::size_t topic_width = 5;
  std::size_t type_width = 4;
  for (const auto& [topic, row] : rows) {
    topic_width = std::max(topic_width, DisplayTopic(topic).size());
    for (const auto& type : row.types) type_width = std::max(type_width, DisplayType(type).size());
  }
  std::printf("%-*s  %-*s  %7s  %7s%s\n", static_cast<int>(topic_width), "TOPIC", static_cast<int>(type_width), "TYPE",
              "WRITERS", "READERS", options.show_dds_names ? "  DDS TOPIC / DDS TYPE" : "");
  for (const auto& [topic, row] : rows) {
    for (const auto& type : row.types) {
      std::printf("%-*s  %-*s  %7d  %7d", static_cast<int>(topic_width), DisplayTopic(topic).c_str(),
                  static_cast<int>(type_width), DisplayType(type).c_str(), row.writers, row.readers);
      if (options.show_dds_names) std::printf("  %s / %s", topic.c_str(), type.c_str());
      std::printf("\n");
    }
  }
  if (rows.empty()) std::fprintf(stderr, "no topics seen on domain %d\n", node.domain_id());
  return 0;
}

int NodeList(const GraphOptions& options) {
  dds::Node node(CliNodeOptions("node_list"));
  std::this_thread::sleep_for(options.discovery_wait);
  std::set<std::string> names;
  for (const auto& participant : node.Graph().participants) {
    if (participant.name.rfind("svr_cli_", 0) == 0) continue;  // other svr invocations
    names.insert(participant.name.empty() ? "<unnamed " + participant.guid_prefix + ">" : participant.name);
  }
  for (const auto& name : names) std::printf("%s\n", name.c_str());
  if (names.empty()) std::fprintf(stderr, "no nodes seen on domain %d\n", node.domain_id());
  return 0;
}

int TopicEcho(const StreamOptions& options, ShutdownSignal& shutdown) {
  dds::Node node(CliNodeOptions("topic_echo"));
  const std::string dds_type = WaitForWriterType(node, options.topic, options.discovery_timeout, shutdown);

  // The compiled-in registry first: it is what decodes ROS 2 drivers, which announce no
  // type information. Otherwise the type object the writer announced.
  eprosima::fastrtps::types::DynamicType_ptr type;
  const dds::TypeRegistry& registry = dds::TypeRegistry::Instance();
  if (const dds::RegisteredType* known = registry.FindByDdsName(dds_type)) {
    type = registry.MakeDynamicType(*known);
  } else {
    const auto deadline = Clock::now() + options.discovery_timeout;
    while (!(type = node.DiscoveredType(dds_type)) && Clock::now() < deadline) {
      if (shutdown.WaitFor(std::chrono::milliseconds(50))) return 0;
    }
    if (!type) {
      throw std::runtime_error("type " + dds_type + " of " + options.topic +
                               " is not compiled into svr and its writer announced no usable type object");
    }
  }

  std::mutex mutex;
  std::uint64_t printed = 0;
  // With --count the echo ends: a writer that dies (or a stale discovery entry) must not keep
  // it waiting forever, so each next sample gets the discovery timeout too.
  auto last_sample = Clock::now();
  bool silent = false;
  dds::PrintOptions print;
  print.max_elements = options.max_elements;
  auto subscription = node.CreateRawSubscription(
      options.topic, dds_type, StreamQos(options), [&](const dds::RawMessage& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        if (options.count && printed >= *options.count) return;
        std::ostringstream text;
        dds::PrintCdr(message.bytes, type, text, print);  // a DecodeError is a counted, logged drop
        std::cout << text.str() << "---" << std::endl;
        ++printed;
        last_sample = Clock::now();
      });
  RunStream(options, shutdown, [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (!options.count) return false;
    silent = printed < *options.count && Clock::now() - last_sample > options.discovery_timeout;
    return printed >= *options.count || silent;
  }, [] {});
  if (silent) {
    throw std::runtime_error("no sample of " + options.topic + " for " + std::to_string(options.discovery_timeout.count()) +
                             " ms after " + std::to_string(printed) + " of " + std::to_string(*options.count) +
                             " (--timeout): its writer may be gone");
  }
  return 0;
}

int TopicHz(const StreamOptions& options, ShutdownSignal& shutdown) {
  dds::Node node(CliNodeOptions("topic_hz"));
  const std::string dds_type = WaitForWriterType(node, options.topic, options.discovery_timeout, shutdown);
  std::mutex mutex;
  std::deque<std::int64_t> arrivals;  // local receive times, steady clock ns
  std::uint64_t total = 0;
  auto subscription = node.CreateRawSubscription(options.topic, dds_type, StreamQos(options),
                                                 [&](const dds::RawMessage&, const dds::MessageInfo&) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
    std::lock_guard<std::mutex> lock(mutex);
    arrivals.push_back(now);
    if (arrivals.size() > options.window + 1) arrivals.pop_front();
    ++total;
  });
  auto report = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (arrivals.size() < 2) {
      std::printf("no new messages\n");
      std::fflush(stdout);
      return;
    }
    double sum = 0, sum_sq = 0, min_gap = 1e300, max_gap = 0;
    for (std::size_t i = 1; i < arrivals.size(); ++i) {
      const double gap = static_cast<double>(arrivals[i] - arrivals[i - 1]) * 1e-9;
      sum += gap;
      sum_sq += gap * gap;
      min_gap = std::min(min_gap, gap);
      max_gap = std::max(max_gap, gap);
    }
    const double n = static_cast<double>(arrivals.size() - 1);
    const double mean = sum / n;
    const double stddev = std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
    std::printf("average rate: %.3f Hz\n\tmin: %.4fs max: %.4fs std dev: %.5fs window: %zu\n", 1.0 / mean, min_gap,
                max_gap, stddev, arrivals.size());
    std::fflush(stdout);
  };
  RunStream(options, shutdown, [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return options.count && total >= *options.count;
  }, report);
  std::printf("received %llu messages on %s (dropped %llu, lost %llu)\n", static_cast<unsigned long long>(total),
              options.topic.c_str(), static_cast<unsigned long long>(subscription->dropped_invalid()),
              static_cast<unsigned long long>(subscription->lost()));
  return total > 0 ? 0 : 3;
}

int TopicBw(const StreamOptions& options, ShutdownSignal& shutdown) {
  dds::Node node(CliNodeOptions("topic_bw"));
  const std::string dds_type = WaitForWriterType(node, options.topic, options.discovery_timeout, shutdown);
  std::mutex mutex;
  struct Sample {
    Clock::time_point at;
    std::size_t bytes;
  };
  std::deque<Sample> samples;
  std::uint64_t total = 0;
  constexpr auto kWindow = std::chrono::seconds(2);
  auto subscription = node.CreateRawSubscription(options.topic, dds_type, StreamQos(options),
                                                 [&](const dds::RawMessage& message, const dds::MessageInfo&) {
    std::lock_guard<std::mutex> lock(mutex);
    samples.push_back({Clock::now(), message.bytes.size()});
    while (!samples.empty() && samples.back().at - samples.front().at > kWindow) samples.pop_front();
    ++total;
  });
  auto report = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (samples.size() < 2) {
      std::printf("no new messages\n");
      std::fflush(stdout);
      return;
    }
    std::size_t bytes = 0, min_size = SIZE_MAX, max_size = 0;
    for (const auto& s : samples) {
      bytes += s.bytes;
      min_size = std::min(min_size, s.bytes);
      max_size = std::max(max_size, s.bytes);
    }
    const double span = std::chrono::duration<double>(samples.back().at - samples.front().at).count();
    const double per_second = span > 0 ? static_cast<double>(bytes - samples.front().bytes) / span : 0.0;
    std::printf("%s/s from %zu messages\n\tMessage size mean: %s min: %s max: %s\n", FormatBytes(per_second).c_str(),
                samples.size(), FormatBytes(static_cast<double>(bytes) / static_cast<double>(samples.size())).c_str(),
                FormatBytes(static_cast<double>(min_size)).c_str(), FormatBytes(static_cast<double>(max_size)).c_str());
    std::fflush(stdout);
  };
  RunStream(options, shutdown, [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return options.count && total >= *options.count;
  }, report);
  return total > 0 ? 0 : 3;
}

}  // namespace svr::cli
