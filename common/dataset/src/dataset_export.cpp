#include "svr/dataset/dataset_export.h"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/msgs/conversion_error.h"
#include "svr/msgs/image.h"
#include "svr/bag/bag_reader.h"
#include "svr/dataset/dataset_writer.h"

namespace svr::dataset {
namespace {

namespace fs = std::filesystem;

constexpr const char* kImageType = "sensor_msgs/msg/Image";




/// 9 significant digits: round-trips a float exactly, and a double to ~1e-9 relative (10 um
/// at 10 km), which is finer than any pose or speed we record.
std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

std::string ResolveImageTopic(const ExportOptions& options, const bag::BagInfo& info) {
  auto type_of = [&](const std::string& name) -> std::optional<std::string> {
    for (const auto& [topic, count] : info.topics) {
      if (topic.name == name) return topic.type;
    }
    return std::nullopt;
  };
  std::string chosen = options.image_topic;
  if (chosen.empty()) {
    for (const char* candidate : kDefaultImageTopics) {
      if (type_of(candidate)) {
        chosen = candidate;
        break;
      }
    }
  }
  if (chosen.empty() || !type_of(chosen)) {
    std::string images;
    for (const auto& [topic, count] : info.topics) {
      if (topic.type == kImageType) images += (images.empty() ? "" : ", ") + topic.name;
    }
    throw std::invalid_argument("export: the bag " + options.bag + " has no image topic " +
                                (chosen.empty() ? std::string(kDefaultImageTopics[0]) + " or " + kDefaultImageTopics[1]
                                                : chosen) +
                                " (its image topics: " + (images.empty() ? "none" : images) + ")");
  }
  if (*type_of(chosen) != kImageType) {
    throw std::invalid_argument("export: topic " + chosen + " has type " + *type_of(chosen) + ", not " + kImageType);
  }
  return chosen;
}

/// The side topics present in the bag must have the type we decode them as: a wrong type
/// would otherwise show up only as every message "failing to decode".
void CheckSideTopicTypes(const ExportTopics& topics, const bag::BagInfo& info) {
  const std::pair<const std::string*, const char*> expected[] = {
      {&topics.drive_command, "svr_msgs/msg/DriveCommand"},   {&topics.wheel_odom, "nav_msgs/msg/Odometry"},
      {&topics.virtual_odom, "nav_msgs/msg/Odometry"},        {&topics.route_command, "svr_msgs/msg/RouteCommand"},
      {&topics.scenario_state, "svr_msgs/msg/ScenarioState"}, {&topics.collisions, "svr_msgs/msg/CollisionEvent"},
  };
  for (const auto& [name, type] : expected) {
    for (const auto& [topic, count] : info.topics) {
      if (topic.name == *name && topic.type != type) {
        throw std::invalid_argument("export: topic " + *name + " has type " + topic.type + ", expected " + type);
      }
    }
  }
}


/// An Image as 8-bit BGR(A-less) or grey, the layouts cv::imwrite stores as PNG.
/// @throws msgs::ConversionError for bad size/step/data; returns an empty Mat for an
///         encoding we do not export.
cv::Mat ToPngLayout(const sensor_msgs::msg::Image& image) {
  const std::string& encoding = image.encoding();
  int conversion = -1;
  if (encoding == "rgb8") conversion = cv::COLOR_RGB2BGR;
  else if (encoding == "rgba8") conversion = cv::COLOR_RGBA2BGR;
  else if (encoding == "bgra8") conversion = cv::COLOR_BGRA2BGR;
  else if (encoding != "bgr8" && encoding != "mono8") return {};
  cv::Mat mat = msgs::ToCvMat(image);
  if (conversion < 0) return mat;
  cv::Mat bgr;
  cv::cvtColor(mat, bgr, conversion);
  return bgr;
}

std::string Summary(const ExportOptions& options, const ExportStats& stats, const bag::BagInfo& info,
                    const std::string& content_hash) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);  // 0.2, not 0.20000000000000001
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "svr_dataset 1 (images/*.png + index.csv)";
  out << YAML::Key << "source_bag" << YAML::Value << fs::absolute(options.bag).lexically_normal().string();
  out << YAML::Key << "bag_starting_time_ns" << YAML::Value << info.starting_time_ns;
  out << YAML::Key << "bag_duration_s" << YAML::Value << static_cast<double>(info.duration_ns) * 1e-9;
  out << YAML::Key << "options" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "image_topic" << YAML::Value << stats.image_topic;
  out << YAML::Key << "resize" << YAML::Value
      << (options.resize_width > 0 ? std::to_string(options.resize_width) + "x" + std::to_string(options.resize_height)
                                   : std::string("none"));
  out << YAML::Key << "max_age_s" << YAML::Value << options.max_age_s;
  if (options.start_s) out << YAML::Key << "start_s" << YAML::Value << *options.start_s;
  if (options.end_s) out << YAML::Key << "end_s" << YAML::Value << *options.end_s;
  out << YAML::Key << "pairing" << YAML::Value
      << "latest message of each side topic received at or before the image's receive time";
  out << YAML::Key << "png_compression" << YAML::Value << options.png_compression;
  out << YAML::EndMap;
  out << YAML::Key << "images_in_range" << YAML::Value << stats.images_in_range;
  out << YAML::Key << "frames_written" << YAML::Value << stats.frames_written;
  out << YAML::Key << "skipped" << YAML::Value << YAML::BeginMap;
  for (std::size_t i = 0; i < kSkipReasonCount; ++i) {
    out << YAML::Key << SkipReasonName(static_cast<SkipReason>(i)) << YAML::Value << stats.skipped[i];
  }
  out << YAML::EndMap;
  out << YAML::Key << "topics" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, topic] : stats.topics) {
    out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "messages" << YAML::Value << topic.messages;
    out << YAML::Key << "decode_failures" << YAML::Value << topic.decode_failures;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::Key << "columns" << YAML::Value << YAML::Flow << DatasetColumns();
  out << YAML::Key << "content_hash" << YAML::Value << content_hash;
  out << YAML::EndMap;
  return out.c_str();
}

}  // namespace

void ExportOptions::Validate() const {
  auto fail = [](const std::string& message) { throw std::invalid_argument("ExportOptions." + message); };
  if (bag.empty()) fail("bag must not be empty");
  if (output_dir.empty()) fail("output_dir must not be empty");
  if ((resize_width == 0) != (resize_height == 0) || resize_width < 0 || resize_height < 0 || resize_width > 16384 ||
      resize_height > 16384) {
    fail("resize must be 0x0 (none) or both in 1..16384 px (got " + std::to_string(resize_width) + "x" +
         std::to_string(resize_height) + ")");
  }
  if (!(max_age_s > 0) || !std::isfinite(max_age_s)) fail("max_age_s must be > 0 s (got " + Number(max_age_s) + ")");
  if (start_s && (!std::isfinite(*start_s) || *start_s < 0)) fail("start_s must be >= 0 s (got " + Number(*start_s) + ")");
  if (end_s && !std::isfinite(*end_s)) fail("end_s must be finite (got " + Number(*end_s) + ")");
  if (start_s && end_s && *end_s <= *start_s) {
    fail("end_s " + Number(*end_s) + " s is not after start_s " + Number(*start_s) + " s");
  }
  if (png_compression < 0 || png_compression > 9) {
    fail("png_compression must be 0-9 (got " + std::to_string(png_compression) + ")");
  }
  if (topics.drive_command.empty() || topics.wheel_odom.empty() || topics.virtual_odom.empty()) {
    fail("topics: drive_command, wheel_odom and virtual_odom must be named");
  }
}


std::uint64_t ExportStats::SkippedTotal() const {
  std::uint64_t total = 0;
  for (std::uint64_t n : skipped) total += n;
  return total;
}

namespace {


// The topics the export reads that the bag has, and how many messages they hold (for the
// progress fraction). Every wanted topic is listed in the summary, present or not: "0
// messages" explains skips.
std::vector<std::string> PresentTopics(const std::vector<std::string>& wanted, const bag::BagInfo& info,
                                       ExportStats& stats, std::uint64_t& messages_selected) {
  std::vector<std::string> present;
  messages_selected = 0;
  for (const std::string& name : wanted) {
    if (name.empty()) continue;
    stats.topics[name];
    for (const auto& [topic, count] : info.topics) {
      if (topic.name == name && std::find(present.begin(), present.end(), name) == present.end()) {
        present.push_back(name);
        messages_selected += count;
      }
    }
  }
  return present;
}

// The image resized as asked (area averaging when shrinking).
cv::Mat Resized(const cv::Mat& pixels, const ExportOptions& options) {
  if (options.resize_width <= 0) return pixels;
  cv::Mat resized;
  const bool shrinking = options.resize_width * options.resize_height < pixels.cols * pixels.rows;
  cv::resize(pixels, resized, cv::Size(options.resize_width, options.resize_height), 0, 0,
             shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return resized;
}

}  // namespace

ExportStats ExportDataset(const ExportOptions& options, const ExportProgress& progress) {
  options.Validate();
  const auto started = std::chrono::steady_clock::now();
  bag::BagReader reader(options.bag);
  const bag::BagInfo info = reader.Info();
  ExportStats stats;
  stats.image_topic = ResolveImageTopic(options, info);
  CheckSideTopicTypes(options.topics, info);
  DatasetWriter writer(options.output_dir, options.png_compression);

  const ExportTopics& t = options.topics;
  std::uint64_t messages_selected = 0;
  reader.SetTopicFilter(PresentTopics({stats.image_topic, t.drive_command, t.wheel_odom, t.virtual_odom, t.route_command,
                                       t.scenario_state, t.collisions},
                                      info, stats, messages_selected));

  const auto offset_ns = [&](double s) { return info.starting_time_ns + static_cast<std::int64_t>(std::llround(s * 1e9)); };
  const std::int64_t from = options.start_s ? offset_ns(*options.start_s) : std::numeric_limits<std::int64_t>::min();
  const std::int64_t to = options.end_s ? offset_ns(*options.end_s) : std::numeric_limits<std::int64_t>::max();
  const auto max_age_ns = static_cast<std::int64_t>(std::llround(options.max_age_s * 1e9));

  LabelTracker side(t);
  sensor_msgs::msg::Image image;  // reused: its ~1 MB data vector keeps its capacity across frames
  std::uint64_t messages_read = 0;
  std::uint64_t images_seen = 0;
  // Receive times are one clock for every topic (header stamps come from several processes,
  // on the system or the simulation clock) and they order the bag, so one pass in time order
  // keeps exactly the side state of each frame: nothing from the future can leak into a row.
  while (auto message = reader.ReadNext()) {
    ++messages_read;
    const std::string& topic = message->topic;
    const std::int64_t now_ns = message->receive_time_ns;
    if (now_ns >= to) break;  // time order: no later message can reach a row
    ExportTopicStats& counts = stats.topics[topic];
    ++counts.messages;
    if (topic != stats.image_topic) {
      counts.decode_failures += static_cast<std::uint64_t>(!side.Observe(topic, message->serialized, now_ns));
      continue;
    }
    if (progress && options.progress_every > 0 && ++images_seen % options.progress_every == 0) {
      progress(stats, messages_selected > 0 ? static_cast<double>(messages_read) / static_cast<double>(messages_selected) : 1.0);
    }
    if (now_ns < from) continue;
    ++stats.images_in_range;
    auto skip = [&](SkipReason reason) { ++stats.skipped[static_cast<std::size_t>(reason)]; };
    if (!dds::DecodeCdr<sensor_msgs::msg::ImagePubSubType>(message->serialized, image)) {
      ++counts.decode_failures;
      skip(SkipReason::kImageUndecodable);
      continue;
    }
    cv::Mat pixels;
    try {
      pixels = ToPngLayout(image);
    } catch (const msgs::ConversionError&) {
      ++counts.decode_failures;
      skip(SkipReason::kImageUndecodable);
      continue;
    }
    if (pixels.empty()) {
      skip(SkipReason::kUnsupportedEncoding);
      continue;
    }
    if (const std::optional<SkipReason> reason = side.MissingOrStale(now_ns, max_age_ns)) {
      skip(*reason);
      continue;
    }
    const auto stamp_ns = static_cast<std::int64_t>(image.header().stamp().sec()) * 1'000'000'000LL +
                          static_cast<std::int64_t>(image.header().stamp().nanosec());
    writer.Write(Resized(pixels, options), side.Row(now_ns, stamp_ns));
    ++stats.frames_written;
  }

  stats.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  writer.Commit(Summary(options, stats, info, writer.ContentHash()));
  return stats;
}

}  // namespace svr::dataset
