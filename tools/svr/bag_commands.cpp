#include "bag_commands.h"

#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "rosgraph_msgs/msg/Clock.h"
#include "svr/base/shutdown.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"
#include "svr/bag/bag_filter.h"
#include "svr/bag/bag_player.h"
#include "svr/bag/bag_publisher.h"
#include "svr/bag/bag_reader.h"
#include "svr/dataset/dataset_export.h"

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

void PrintInfo(const bag::BagInfo& info) {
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

/// "200x88" -> {200, 88}.
/// @throws std::invalid_argument naming the text.
std::pair<int, int> ParseSize(const std::string& text) {
  int width = 0;
  int height = 0;
  char x = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &rest) != 3 || (x != 'x' && x != 'X') || width <= 0 ||
      height <= 0) {
    throw std::invalid_argument("--size '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 200x88");
  }
  return {width, height};
}

}  // namespace

int BagInfo(const std::string& path) {
  bag::BagReader reader(path);
  PrintInfo(reader.Info());
  return 0;
}

int BagReindex(const std::string& path) {
  const bag::BagInfo info = bag::Reindex(path);
  std::printf("rebuilt %s/metadata.yaml\n", path.c_str());
  PrintInfo(info);
  return 0;
}

int BagFilter(const std::string& input, const std::string& output, std::optional<double> start_s,
              std::optional<double> end_s, const std::vector<std::string>& topics) {
  bag::FilterOptions options;
  options.start_s = start_s;
  options.end_s = end_s;
  options.topics = topics;
  const bag::BagInfo info = bag::FilterBag(input, output, options);
  std::printf("wrote %s\n", output.c_str());
  PrintInfo(info);
  return 0;
}

int BagPlay(const BagPlayCommand& command, ShutdownSignal& shutdown) {
  // Clouds and images pass through a copy or two each (bag row, sample): with glibc's defaults
  // every one is a fresh mmap (page faults while copying) and munmap (a TLB shootdown on every
  // core running a thread of this process). Keep them on the heap, as BagExport does.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  bag::PlayOptions options;
  options.rate = command.rate;
  options.start_offset_s = command.start_offset_s;
  options.loop = command.loop;
  options.topics = command.topics;
  // A cloud's or an image's publish (up to milliseconds) must not delay the IMU due meanwhile:
  // topics with messages of 64 KiB or more are published from threads of their own
  // (DataWriter::write is thread-safe; each topic's messages keep their order) and from a
  // participant of their own (below).
  options.own_thread_min_bytes = bag::PlayOptions::kLargeMessageBytes;
  options.realtime_priority = command.realtime_priority;
  bag::BagPlayer player(command.path, options);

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
  // Replayed as offered when recorded; large topics from a participant of their own.
  std::map<std::string, bag::PublishRoute> routes;
  for (const auto& [topic, count] : player.info().topics) {
    if (!options.topics.empty() && std::find(options.topics.begin(), options.topics.end(), topic.name) == options.topics.end()) {
      continue;
    }
    routes[topic.name] = {remap.count(topic.name) != 0 ? remap[topic.name] : topic.name, bag::RecordedQos(topic)};
  }
  bag::BagPublisher publisher(node, player.info(), routes, player.own_thread_topics());
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock;
  if (command.clock) clock = node.CreatePublisher<rosgraph_msgs::msg::Clock>(dds::topics::kClock, dds::TopicQos::Sensor(1));

  if (command.wait_for_subscribers_s > 0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(command.wait_for_subscribers_s);
    while (!publisher.AllMatched() && std::chrono::steady_clock::now() < deadline) {
      if (shutdown.WaitFor(std::chrono::milliseconds(20))) return 0;
    }
    if (!publisher.AllMatched()) std::fprintf(stderr, "svr bag play: not every topic has a subscriber; playing anyway\n");
  }

  // Said before playing, not after: a long play should not be found out at its end.
  const std::string refusal = bag::RealtimePriorityRefusal(options.realtime_priority);
  if (!refusal.empty()) {
    std::fprintf(stderr,
                 "svr bag play: real-time priority %d refused (%s): playing with the normal scheduler, whose "
                 "wake-ups are late by milliseconds on a busy machine (grant CAP_SYS_NICE or an RLIMIT_RTPRIO of "
                 "%d, e.g. LimitRTPRIO= in a systemd unit; --realtime-priority 0 skips the attempt)\n",
                 options.realtime_priority, refusal.c_str(), options.realtime_priority);
  }
  std::fprintf(stderr, "playing %s: %llu messages, %.1f s at rate %.2f\n", command.path.c_str(),
               static_cast<unsigned long long>(player.info().message_count),
               static_cast<double>(player.info().duration_ns) * 1e-9, options.rate);
  const bag::PlayStats stats = player.Play(
      [&](const bag::BagMessage& message) { publisher.Publish(message); },
      [&] { return shutdown.Requested(); },
      [&](std::int64_t bag_time_ns) {  // serialized and non-decreasing (BagPlayer::Play)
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
  const std::string scheduler =
      stats.realtime ? "SCHED_FIFO " + std::to_string(options.realtime_priority) : std::string("the normal scheduler");
  std::printf("played %llu messages (%llu failed) with %s, lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              static_cast<unsigned long long>(stats.messages), static_cast<unsigned long long>(publisher.failed()),
              scheduler.c_str(), percentile(0.5), percentile(0.99), percentile(1.0));
  return publisher.failed() == 0 ? 0 : 1;
}

int BagExport(const BagExportCommand& command) {
  // Every camera frame passes through several ~1 MB buffers (bag row, CDR, pixels). With
  // glibc's defaults each is mmapped or the heap top is trimmed and regrown per frame, and the
  // page faults cost 4x the actual work (79 vs 353 frames/s at 200x88). Keep them on the
  // heap: this process exits after the export, so the retained memory does not matter.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  dataset::ExportOptions options;
  options.bag = command.bag;
  options.output_dir = command.output;
  options.image_topic = command.image_topic;
  options.max_age_s = command.max_age_s;
  options.start_s = command.start_s;
  options.end_s = command.end_s;
  dataset::ExportStats stats;
  // Bad arguments, a missing bag and an output that holds files are the caller's to fix: exit 2,
  // before anything is written. Failures while reading or writing are left to main (exit 1).
  try {
    if (!command.size.empty()) std::tie(options.resize_width, options.resize_height) = ParseSize(command.size);
    if (!std::filesystem::exists(command.bag)) throw std::invalid_argument("bag '" + command.bag + "' does not exist");
    stats = dataset::ExportDataset(options, [](const dataset::ExportStats& so_far, double fraction) {
      std::fprintf(stderr, "svr bag export: %5.1f%%  %llu frames written, %llu skipped\n", 100.0 * fraction,
                   static_cast<unsigned long long>(so_far.frames_written),
                   static_cast<unsigned long long>(so_far.SkippedTotal()));
    });
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr bag export: %s\n", error.what());
    return 2;
  }

  std::printf("wrote %s: %llu frames from %s (%llu images in range) in %.1f s (%.0f frames/s)\n", command.output.c_str(),
              static_cast<unsigned long long>(stats.frames_written), stats.image_topic.c_str(),
              static_cast<unsigned long long>(stats.images_in_range), stats.elapsed_s,
              stats.elapsed_s > 0 ? static_cast<double>(stats.frames_written) / stats.elapsed_s : 0.0);
  for (std::size_t i = 0; i < dataset::kSkipReasonCount; ++i) {
    if (stats.skipped[i] == 0) continue;
    std::printf("  skipped %-22s %llu\n", dataset::SkipReasonName(static_cast<dataset::SkipReason>(i)),
                static_cast<unsigned long long>(stats.skipped[i]));
  }
  for (const auto& [topic, counts] : stats.topics) {
    std::printf("  %-32s %8llu messages", topic.c_str(), static_cast<unsigned long long>(counts.messages));
    if (counts.decode_failures > 0) {
      std::printf(", %llu did not decode", static_cast<unsigned long long>(counts.decode_failures));
    }
    std::printf("%s\n", counts.messages == 0 ? "  (not in the bag)" : "");
  }
  if (stats.frames_written == 0) {
    std::fprintf(stderr, "svr bag export: no frame written (see the skip reasons above)\n");
    return 1;
  }
  return 0;
}

}  // namespace svr::cli
