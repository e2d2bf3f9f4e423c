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

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/image.h"
#include "svr/bag/bag_reader.h"
#include "svr/dataset/dataset_writer.h"
#include "svr_msgs/msg/CollisionEventPubSubTypes.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "svr_msgs/msg/RouteCommandPubSubTypes.h"
#include "svr_msgs/msg/ScenarioStatePubSubTypes.h"

namespace svr::dataset {
namespace {

namespace fs = std::filesystem;
namespace dc = svr_msgs::msg::DriveCommand_Constants;
namespace ss = svr_msgs::msg::ScenarioState_Constants;

constexpr const char* kImageType = "sensor_msgs/msg/Image";

/// The latest decoded message of one side topic and when the recorder received it.
template <class Msg>
struct Latest {
  std::optional<Msg> message;
  std::int64_t receive_time_ns = 0;
};

const char* PhaseName(std::uint8_t phase) {
  switch (phase) {
    case ss::PHASE_WAITING_FOR_EGO: return "WAITING_FOR_EGO";
    case ss::PHASE_RUNNING: return "RUNNING";
    case ss::PHASE_FINISHED: return "FINISHED";
    default: return "UNKNOWN";
  }
}

const char* OutcomeName(std::uint8_t outcome) {
  switch (outcome) {
    case ss::OUTCOME_PENDING: return "PENDING";
    case ss::OUTCOME_PASSED: return "PASSED";
    case ss::OUTCOME_FAILED: return "FAILED";
    default: return "UNKNOWN";
  }
}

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

double YawOf(const geometry_msgs::msg::Quaternion& q_msg) {
  const Eigen::Quaterniond q = msgs::ToEigen(q_msg);  // throws ConversionError for a non-unit q
  // Rotation about z of R_virtual_base (ZYX Euler), in (-pi, pi].
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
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

const char* SkipReasonName(SkipReason reason) {
  switch (reason) {
    case SkipReason::kNoDriveCommand: return "no_drive_command";
    case SkipReason::kStaleDriveCommand: return "stale_drive_command";
    case SkipReason::kNoSpeed: return "no_speed";
    case SkipReason::kStaleSpeed: return "stale_speed";
    case SkipReason::kNoPose: return "no_pose";
    case SkipReason::kStalePose: return "stale_pose";
    case SkipReason::kImageUndecodable: return "image_undecodable";
    case SkipReason::kUnsupportedEncoding: return "unsupported_encoding";
  }
  return "unknown";
}

std::uint64_t ExportStats::SkippedTotal() const {
  std::uint64_t total = 0;
  for (std::uint64_t n : skipped) total += n;
  return total;
}

namespace {

// The latest message of each side topic received at or before the current image, on the
// recorder's clock (the state the policy could have had when the frame arrived).
struct SideState {
  Latest<svr_msgs::msg::DriveCommand> drive;
  Latest<nav_msgs::msg::Odometry> wheel;
  Latest<nav_msgs::msg::Odometry> pose;
  double pose_yaw = 0;
  Latest<svr_msgs::msg::RouteCommand> route;
  Latest<svr_msgs::msg::ScenarioState> scenario;
  std::uint64_t ego_collisions = 0;  // CollisionEvents involving the ego since the scenario began

  // Takes one side topic's message. Returns how many of its decodings failed (0 or 1); a
  // message that fails keeps the previous state, which then ages out by max_age_s.
  int Observe(const ExportTopics& t, const std::string& topic, const std::vector<std::uint8_t>& cdr, std::int64_t now_ns) {
    if (topic == t.drive_command) {
      svr_msgs::msg::DriveCommand command;
      if (!dds::DecodeCdr<svr_msgs::msg::DriveCommandPubSubType>(cdr, command)) return 1;
      drive = {std::move(command), now_ns};
    } else if (topic == t.wheel_odom || topic == t.virtual_odom) {
      // Both may name one topic (e.g. the ground truth as pose and speed); each keeps its own state.
      nav_msgs::msg::Odometry odom;
      if (!dds::DecodeCdr<nav_msgs::msg::OdometryPubSubType>(cdr, odom)) return 1;
      int failures = 0;
      if (topic == t.virtual_odom) {
        try {
          pose_yaw = YawOf(odom.pose().pose().orientation());
          pose = {odom, now_ns};
        } catch (const msgs::ConversionError&) {
          failures = 1;  // a non-unit quaternion: the pose is not usable
        }
      }
      if (topic == t.wheel_odom) wheel = {odom, now_ns};
      return failures;
    } else if (topic == t.route_command) {
      svr_msgs::msg::RouteCommand command;
      if (!dds::DecodeCdr<svr_msgs::msg::RouteCommandPubSubType>(cdr, command)) return 1;
      route = {std::move(command), now_ns};
    } else if (topic == t.scenario_state) {
      svr_msgs::msg::ScenarioState state;
      if (!dds::DecodeCdr<svr_msgs::msg::ScenarioStatePubSubType>(cdr, state)) return 1;
      // A new scenario (another name, or its clock starting over) clears "collided".
      if (scenario.message &&
          (scenario.message->scenario() != state.scenario() || state.scenario_time() < scenario.message->scenario_time())) {
        ego_collisions = 0;
      }
      scenario = {std::move(state), now_ns};
    } else if (topic == t.collisions) {
      svr_msgs::msg::CollisionEvent event;
      if (!dds::DecodeCdr<svr_msgs::msg::CollisionEventPubSubType>(cdr, event)) return 1;
      if (event.first() == "ego" || event.other() == "ego") ++ego_collisions;
    }
    return 0;
  }

  // Why a frame at @p now_ns cannot be a row, in the order of importance: the action label
  // first, then the inputs; nullopt if every input is there and fresh.
  std::optional<SkipReason> MissingOrStale(std::int64_t now_ns, std::int64_t max_age_ns) const {
    const auto check = [&](std::int64_t received_ns, bool have, SkipReason absent, SkipReason stale) -> std::optional<SkipReason> {
      if (!have) return absent;
      if (now_ns - received_ns > max_age_ns) return stale;
      return std::nullopt;
    };
    if (auto reason = check(drive.receive_time_ns, drive.message.has_value(), SkipReason::kNoDriveCommand,
                            SkipReason::kStaleDriveCommand)) {
      return reason;
    }
    if (auto reason = check(wheel.receive_time_ns, wheel.message.has_value(), SkipReason::kNoSpeed, SkipReason::kStaleSpeed)) {
      return reason;
    }
    return check(pose.receive_time_ns, pose.message.has_value(), SkipReason::kNoPose, SkipReason::kStalePose);
  }

  // The row of a frame received at @p now_ns and captured at @p stamp_ns.
  DatasetRow Row(std::int64_t now_ns, std::int64_t stamp_ns) const {
    const auto& d = *drive.message;
    const auto age_s = [&](std::int64_t received_ns) { return static_cast<double>(now_ns - received_ns) * 1e-9; };
    DatasetRow row;
    row.time_ns = now_ns;
    row.image_stamp_ns = stamp_ns;
    row.steer = d.steer();
    row.throttle = d.throttle();
    row.brake = d.brake();
    row.command = d.command();
    row.drive_source = d.source();
    row.drive_age_s = age_s(drive.receive_time_ns);
    row.speed_mps = wheel.message->twist().twist().linear().x();
    row.speed_age_s = age_s(wheel.receive_time_ns);
    const auto& p = pose.message->pose().pose().position();
    row.pose_x_m = p.x();
    row.pose_y_m = p.y();
    row.pose_yaw_rad = pose_yaw;
    row.pose_age_s = age_s(pose.receive_time_ns);
    if (route.message) {
      row.route_command = route.message->command();
      row.distance_to_junction_m = route.message->distance_to_junction();
    }
    if (scenario.message) {
      row.scenario = ScenarioTags{scenario.message->scenario(), PhaseName(scenario.message->phase()),
                                  OutcomeName(scenario.message->outcome())};
    }
    row.collided = ego_collisions > 0 || (scenario.message && scenario.message->collisions() > 0);
    return row;
  }
};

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

  SideState side;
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
      counts.decode_failures += static_cast<std::uint64_t>(side.Observe(t, topic, message->serialized, now_ns));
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
