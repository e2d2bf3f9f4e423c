#include "bag_commands.h"

#include <algorithm>
#include <cstdio>

#include <map>
#include <thread>

#include "rosgraph_msgs/msg/Clock.h"
#include "svr/base/shutdown.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/recorder/bag_filter.h"
#include "svr/recorder/bag_player.h"
#include "svr/recorder/bag_reader.h"

namespace svr::cli {
namespace {

std::string Bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int unit = 0;
  while (bytes >= 1024 && unit < 4) {
    bytes /= 1024;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f %s", bytes, units[unit]);
  return text;
}

void PrintInfo(const recorder::BagInfo& info) {
  const double duration_s = static_cast<double>(info.duration_ns) * 1e-9;
  std::printf("Files:             %zu\n", info.files.size());
  for (const auto& file : info.files) {
    std::printf("                   %s (%llu messages)\n", file.relative_path.c_str(),
                static_cast<unsigned long long>(file.message_count));
  }
  std::printf("Bag size:          %s\n", Bytes(static_cast<double>(info.size_bytes)).c_str());
  std::printf("Storage id:        %s\n", info.storage_identifier.c_str());
  std::printf("Duration:          %.3f s\n", duration_s);
  std::printf("Start:             %lld.%09lld s since the epoch\n",
              static_cast<long long>(info.starting_time_ns / 1'000'000'000LL),
              static_cast<long long>(info.starting_time_ns % 1'000'000'000LL));
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(info.message_count));
  std::printf("Topics:\n");
  std::size_t width = 5;
  for (const auto& [topic, count] : info.topics) width = std::max(width, topic.name.size());
  for (const auto& [topic, count] : info.topics) {
    const double rate = duration_s > 0 ? static_cast<double>(count) / duration_s : 0.0;
    std::printf("  %-*s  %-32s  %8llu msgs  %8.2f Hz  %s\n", static_cast<int>(width), topic.name.c_str(),
                topic.type.c_str(), static_cast<unsigned long long>(count), rate, topic.serialization_format.c_str());
  }
}

}  // namespace

int BagInfo(const std::string& path) {
  recorder::BagReader reader(path);
  PrintInfo(reader.Info());
  return 0;
}

int BagReindex(const std::string& path) {
  const recorder::BagInfo info = recorder::Reindex(path);
  std::printf("rebuilt %s/metadata.yaml\n", path.c_str());
  PrintInfo(info);
  return 0;
}

int BagFilter(const std::string& input, const std::string& output, std::optional<double> start_s,
              std::optional<double> end_s, const std::vector<std::string>& topics) {
  recorder::FilterOptions options;
  options.start_s = start_s;
  options.end_s = end_s;
  options.topics = topics;
  const recorder::BagInfo info = recorder::FilterBag(input, output, options);
  std::printf("wrote %s\n", output.c_str());
  PrintInfo(info);
  return 0;
}

int BagPlay(const BagPlayCommand& command, ShutdownSignal& shutdown) {
  recorder::PlayOptions options;
  options.rate = command.rate;
  options.start_offset_s = command.start_offset_s;
  options.loop = command.loop;
  options.topics = command.topics;
  recorder::BagPlayer player(command.path, options);

  std::map<std::string, std::string> remap;
  for (const std::string& rule : command.remaps) {
    const auto at = rule.find(":=");
    if (at == std::string::npos || at == 0 || at + 2 >= rule.size()) {
      throw std::invalid_argument("--remap '" + rule + "': expected FROM:=TO");
    }
    remap[rule.substr(0, at)] = rule.substr(at + 2);
  }

  dds::NodeOptions node_options;
  node_options.name = "svr_bag_play";
  node_options.heartbeat_period = std::chrono::milliseconds{0};
  dds::Node node(node_options);
  std::map<std::string, std::unique_ptr<dds::Publisher<dds::RawMessage>>> publishers;
  for (const auto& [topic, count] : player.info().topics) {
    if (!options.topics.empty() && std::find(options.topics.begin(), options.topics.end(), topic.name) == options.topics.end()) {
      continue;
    }
    const auto dds_type = dds::DdsTypeNameFromRos(topic.type);
    if (!dds_type) throw std::runtime_error("topic " + topic.name + " has type '" + topic.type + "', not pkg/msg/Name");
    // Replay as offered when recorded (rmw enums: reliability 2 = best effort, durability
    // 1 = transient local); reliable when the bag does not say.
    const bool best_effort = topic.offered_qos_profiles.find("reliability: 2") != std::string::npos;
    const bool transient_local = topic.offered_qos_profiles.find("durability: 1") != std::string::npos;
    dds::TopicQos qos = transient_local ? dds::TopicQos::Static(1) : dds::TopicQos::State();
    qos = qos.WithReliable(!best_effort).WithDepth(transient_local ? 1 : 100);
    const std::string out_topic = remap.count(topic.name) != 0 ? remap[topic.name] : topic.name;
    publishers[topic.name] = node.CreateRawPublisher(out_topic, *dds_type, qos);
  }
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock;
  if (command.clock) clock = node.CreatePublisher<rosgraph_msgs::msg::Clock>(dds::topics::kClock, dds::TopicQos::Sensor(1));

  if (command.wait_for_subscribers_s > 0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(command.wait_for_subscribers_s);
    auto all_matched = [&] {
      for (const auto& [topic, publisher] : publishers) {
        if (publisher->MatchedReaders() == 0) return false;
      }
      return true;
    };
    while (!all_matched() && std::chrono::steady_clock::now() < deadline) {
      if (shutdown.WaitFor(std::chrono::milliseconds(20))) return 0;
    }
    if (!all_matched()) std::fprintf(stderr, "svr bag play: not every topic has a subscriber; playing anyway\n");
  }

  std::fprintf(stderr, "playing %s: %llu messages, %.1f s at rate %.2f\n", command.path.c_str(),
               static_cast<unsigned long long>(player.info().message_count),
               static_cast<double>(player.info().duration_ns) * 1e-9, options.rate);
  std::uint64_t failed = 0;
  const recorder::PlayStats stats = player.Play(
      [&](const recorder::BagMessage& message) {
        dds::RawMessage raw;
        raw.bytes = message.serialized;
        if (!publishers.at(message.topic)->Publish(raw)) ++failed;
      },
      [&] { return shutdown.Requested(); },
      [&](std::int64_t bag_time_ns) {
        if (!clock) return;
        rosgraph_msgs::msg::Clock tick;
        tick.clock().sec(static_cast<std::int32_t>(bag_time_ns / 1'000'000'000LL));
        tick.clock().nanosec(static_cast<std::uint32_t>(bag_time_ns % 1'000'000'000LL));
        clock->Publish(tick);
      });
  // Reliable readers may still be acknowledging the last samples.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));

  std::vector<std::int64_t> lateness = stats.lateness_ns;
  std::sort(lateness.begin(), lateness.end());
  auto percentile = [&](double q) {
    return lateness.empty() ? 0.0
                            : static_cast<double>(lateness[static_cast<std::size_t>(q * static_cast<double>(lateness.size() - 1))]) * 1e-6;
  };
  std::printf("played %llu messages (%llu failed), lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              static_cast<unsigned long long>(stats.messages), static_cast<unsigned long long>(failed), percentile(0.5),
              percentile(0.99), percentile(1.0));
  return failed == 0 ? 0 : 1;
}

}  // namespace svr::cli
