#include "synthesis_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bag_poses.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"
#include "svr/sim/robot_sensors.h"
#include "svr/metrics/object_deviation.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"
#include "svr_msgs/msg/SynthesisReportPubSubTypes.h"

namespace svr::cli {
namespace {

namespace topics = dds::topics;
namespace ReportSource = svr_msgs::msg::SynthesisReport_Constants;

/// The virtual camera's pose and instance image carry the virtual frame's own stamp, which the
/// report gives to the microsecond (virtual_stamp_offset_ms): 1 ms is a generous match.
constexpr std::int64_t kSameFrameNs = 1'000'000;
/// Obstacles are published every simulation step (20 Hz): the nearest is within 25 ms.
constexpr std::int64_t kMaxObstacleGapNs = 50'000'000;
/// Ground truth comes at 100 Hz; interpolate across at most one lost sample.
constexpr std::int64_t kMaxTruthGapNs = 20'000'000;
constexpr double kGoodOd = 0.05;
constexpr double kBadOd = 0.10;

struct Box {
  std::uint16_t instance = 0;
  Eigen::Isometry3d X_virtual_box = Eigen::Isometry3d::Identity();  ///< box centre
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

struct Report {
  std::int64_t real_ns = 0;
  std::int64_t virtual_ns = 0;
  Eigen::Matrix3d H_real_virtual = Eigen::Matrix3d::Identity();  ///< from the virtual image's pixels
  int overscan_px = 0;  ///< of the virtual image beyond the real one
  std::map<std::uint16_t, Eigen::Matrix3d> object_warps;  ///< depth warp: per instance
  std::uint8_t source = ReportSource::SOURCE_IDENTITY;
  std::string rejection;           ///< of the frame's own estimate ("accepted")
  std::uint32_t matches = 0;       ///< the matcher's
  std::uint32_t on_objects = 0;    ///< of those, on the virtual objects
  std::uint32_t for_the_fit = 0;   ///< after that and MAAF
};

struct Recorded {
  std::vector<StampedPose> truth;  ///< X_physical_base
  std::optional<Eigen::Isometry3d> X_virtual_physical;
  std::map<std::int64_t, Eigen::Isometry3d> render_poses;  ///< X_virtual_base of each virtual camera frame
  std::map<std::int64_t, std::map<std::uint16_t, int>> instance_pixels;  ///< per virtual frame: instance -> pixels
  std::map<std::int64_t, std::vector<Box>> obstacles;
  std::vector<Report> reports;
  std::optional<geometry::CameraIntrinsics> camera_info;
  std::map<std::string, std::uint64_t> decode_failures;  ///< per topic
};

/// Pixels per instance id of a 16UC1 instance image; nullopt for another encoding or a
/// truncated buffer.
std::optional<std::map<std::uint16_t, int>> CountInstances(const sensor_msgs::msg::Image& image) {
  if (image.encoding() != "16UC1" || image.width() == 0 || image.height() == 0 ||
      image.step() < 2 * image.width() || image.data().size() < static_cast<std::size_t>(image.step()) * image.height()) {
    return std::nullopt;
  }
  std::map<std::uint16_t, int> counts;
  for (std::uint32_t row = 0; row < image.height(); ++row) {
    const std::uint8_t* pixel = image.data().data() + static_cast<std::size_t>(row) * image.step();
    for (std::uint32_t column = 0; column < image.width(); ++column, pixel += 2) {
      const std::uint16_t id = image.is_bigendian() ? static_cast<std::uint16_t>(pixel[0] << 8 | pixel[1])
                                                    : static_cast<std::uint16_t>(pixel[1] << 8 | pixel[0]);
      if (id != 0) ++counts[id];
    }
  }
  return counts;
}

Recorded ReadBag(const std::string& path) {
  const std::map<std::string, std::string> types = {
      {topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry"},
      {topics::kSimVirtualFromReal, "geometry_msgs/msg/TransformStamped"},
      {topics::kVirtualCameraPose, "geometry_msgs/msg/PoseStamped"},
      {topics::kVirtualCameraInstances, "sensor_msgs/msg/Image"},
      {topics::kVirtualObstacles, "svr_msgs/msg/ObstacleArray"},
      {topics::kSynthesisReport, "svr_msgs/msg/SynthesisReport"},
      {topics::kRealCameraInfo, "sensor_msgs/msg/CameraInfo"},
  };
  Recorded recorded;
  recorded.decode_failures = ReadTopics(path, types, [&recorded](const bag::BagMessage& message) {
    const std::string& topic = message.topic;
    bool decoded = false;
    if (topic == topics::kSimGroundTruthOdom) {
      nav_msgs::msg::Odometry odom;
      if ((decoded = dds::DecodeCdr<nav_msgs::msg::OdometryPubSubType>(message.serialized, odom))) {
        AppendPose(recorded.truth, odom);
      }
    } else if (topic == topics::kSimVirtualFromReal) {
      geometry_msgs::msg::TransformStamped offset;
      if ((decoded = dds::DecodeCdr<geometry_msgs::msg::TransformStampedPubSubType>(message.serialized, offset))) {
        recorded.X_virtual_physical = msgs::ToEigen(offset.transform());
      }
    } else if (topic == topics::kVirtualCameraPose) {
      geometry_msgs::msg::PoseStamped pose;
      if ((decoded = dds::DecodeCdr<geometry_msgs::msg::PoseStampedPubSubType>(message.serialized, pose))) {
        recorded.render_poses[msgs::ToNanoseconds(pose.header().stamp())] = msgs::ToEigen(pose.pose());
      }
    } else if (topic == topics::kVirtualCameraInstances) {
      sensor_msgs::msg::Image image;
      if (dds::DecodeCdr<sensor_msgs::msg::ImagePubSubType>(message.serialized, image)) {
        if (auto counts = CountInstances(image)) {
          recorded.instance_pixels[msgs::ToNanoseconds(image.header().stamp())] = std::move(*counts);
          decoded = true;
        }
      }
    } else if (topic == topics::kVirtualObstacles) {
      svr_msgs::msg::ObstacleArray array;
      if ((decoded = dds::DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(message.serialized, array))) {
        std::vector<Box> boxes;
        for (const svr_msgs::msg::Obstacle& obstacle : array.obstacles()) {
          boxes.push_back({obstacle.instance(), msgs::ToEigen(obstacle.pose()), msgs::ToEigen(obstacle.size())});
        }
        recorded.obstacles[msgs::ToNanoseconds(array.header().stamp())] = std::move(boxes);
      }
    } else if (topic == topics::kSynthesisReport) {
      svr_msgs::msg::SynthesisReport report;
      if ((decoded = dds::DecodeCdr<svr_msgs::msg::SynthesisReportPubSubType>(message.serialized, report))) {
        Report r;
        r.real_ns = msgs::ToNanoseconds(report.header().stamp());
        for (int i = 0; i < 9; ++i) r.H_real_virtual(i / 3, i % 3) = report.H_real_virtual()[i];
        r.overscan_px = report.overscan_px();
        bool warps_finite = true;
        for (const svr_msgs::msg::ObjectWarp& w : report.object_warps()) {
          Eigen::Matrix3d H;
          for (int i = 0; i < 9; ++i) H(i / 3, i % 3) = w.H_real_virtual()[i];
          warps_finite = warps_finite && H.allFinite();
          r.object_warps[w.instance()] = H;
        }
        r.source = report.transform_source();
        r.rejection = report.rejection();
        r.matches = report.matches_before_filter();
        r.on_objects = report.matches_on_objects();
        r.for_the_fit = report.matches_after_filter();
        const double offset_ms = report.virtual_stamp_offset_ms();
        decoded = r.H_real_virtual.allFinite() && warps_finite && std::isfinite(offset_ms) &&
                  std::abs(offset_ms) < 1e6;
        if (decoded) {
          r.virtual_ns = r.real_ns + std::llround(offset_ms * 1e6);
          recorded.reports.push_back(r);
        }
      }
    } else if (topic == topics::kRealCameraInfo) {
      sensor_msgs::msg::CameraInfo info;
      if ((decoded = dds::DecodeCdr<sensor_msgs::msg::CameraInfoPubSubType>(message.serialized, info)) &&
          !recorded.camera_info) {
        recorded.camera_info = msgs::FromCameraInfo(info);  // throws ConversionError for a bad K
      }
    }
    return decoded;
  });
  return recorded;
}

/// The entry of @p series nearest to @p t_ns, if within @p max_gap_ns.
template <class Value>
const Value* Nearest(const std::map<std::int64_t, Value>& series, std::int64_t t_ns, std::int64_t max_gap_ns) {
  const auto after = series.lower_bound(t_ns);
  const Value* best = nullptr;
  std::int64_t best_gap = max_gap_ns + 1;
  if (after != series.end() && after->first - t_ns < best_gap) {
    best_gap = after->first - t_ns;
    best = &after->second;
  }
  if (after != series.begin() && t_ns - std::prev(after)->first < best_gap) best = &std::prev(after)->second;
  return best;
}

struct Evaluated {
  double od = 0;           ///< with the report's H
  double od_identity = 0;  ///< the same object without registration
  std::uint8_t source = 0;
};

struct Tally {
  std::vector<Evaluated> objects;
  std::size_t frames_with_objects = 0;
  std::size_t no_object_in_view = 0;
  std::size_t no_ground_truth = 0;
  std::size_t no_render_pose = 0;
  std::size_t no_instances = 0;
  std::size_t no_obstacles = 0;
};

Tally Evaluate(const Recorded& recorded, const geometry::CameraIntrinsics& camera, const Eigen::Isometry3d& X_base_camera,
               int min_object_pixels) {
  Tally tally;
  for (const Report& report : recorded.reports) {
    const std::optional<Eigen::Isometry3d> X_physical_base =
        InterpolatePose(recorded.truth, report.real_ns, kMaxTruthGapNs);
    const Eigen::Isometry3d* X_virtual_render = Nearest(recorded.render_poses, report.virtual_ns, kSameFrameNs);
    const auto* pixels = Nearest(recorded.instance_pixels, report.virtual_ns, kSameFrameNs);
    const std::vector<Box>* boxes = Nearest(recorded.obstacles, report.virtual_ns, kMaxObstacleGapNs);
    if (!X_physical_base) {
      ++tally.no_ground_truth;
      continue;
    }
    if (X_virtual_render == nullptr) {
      ++tally.no_render_pose;
      continue;
    }
    if (pixels == nullptr) {
      ++tally.no_instances;
      continue;
    }
    if (boxes == nullptr) {
      ++tally.no_obstacles;
      continue;
    }
    const Eigen::Isometry3d X_camera_virtual_rendered = (*X_virtual_render * X_base_camera).inverse();
    const Eigen::Isometry3d X_camera_virtual_true =
        (*recorded.X_virtual_physical * *X_physical_base * X_base_camera).inverse();
    const auto project = [&camera](const Eigen::Vector3d& p_camera) {
      return metrics::ProjectPinhole(p_camera, camera.fx, camera.fy, camera.cx, camera.cy);
    };
    bool any = false;
    for (const Box& box : *boxes) {
      const auto shown = pixels->find(box.instance);
      if (shown == pixels->end() || shown->second < min_object_pixels) continue;
      std::vector<Eigen::Vector2d> truth;
      std::vector<Eigen::Vector2d> synthesized;
      std::vector<Eigen::Vector2d> unregistered;
      const auto warp = report.object_warps.find(box.instance);
      const Eigen::Matrix3d& H = warp != report.object_warps.end() ? warp->second : report.H_real_virtual;
      // v in the real camera's pixels is where the object is without registration; the
      // virtual image (and so H) has the overscan margin on top.
      const Eigen::Vector2d overscan(report.overscan_px, report.overscan_px);
      for (const Eigen::Vector3d& corner : metrics::BoxCorners(box.size, -box.size.z() / 2)) {
        const Eigen::Vector3d p_virtual = box.X_virtual_box * corner;
        const auto v = project(X_camera_virtual_rendered * p_virtual);
        const auto g = project(X_camera_virtual_true * p_virtual);
        if (!v || !g) continue;  // behind either camera: left out, as in the benchmark
        const auto s = metrics::ApplyHomography(H, *v + overscan);
        if (!s) continue;
        truth.push_back(*g);
        synthesized.push_back(*s);
        unregistered.push_back(*v);
      }
      if (truth.size() < 4) continue;
      tally.objects.push_back({metrics::ObjectDeviation(truth, synthesized, camera.width, camera.height),
                               metrics::ObjectDeviation(truth, unregistered, camera.width, camera.height),
                               report.source});
      any = true;
    }
    if (any) {
      ++tally.frames_with_objects;
    } else {
      ++tally.no_object_in_view;
    }
  }
  return tally;
}

std::string Percent(double share) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f %%", 100.0 * share);
  return text;
}

/// "mean (n)" of the OD of the objects @p select keeps.
template <class Select>
std::string MeanOd(const std::vector<Evaluated>& objects, Select select) {
  double sum = 0;
  std::size_t n = 0;
  for (const Evaluated& object : objects) {
    if (!select(object)) continue;
    sum += object.od;
    ++n;
  }
  return n == 0 ? "- (0)" : Percent(sum / static_cast<double>(n)) + " (" + std::to_string(n) + ")";
}

/// "reason n, reason n" of the frames whose own estimate was rejected, most frequent first.
std::string RejectionCounts(const std::vector<Report>& reports) {
  std::map<std::string, int> counts;
  for (const Report& report : reports) {
    if (report.rejection != "accepted" && !report.rejection.empty()) ++counts[report.rejection];
  }
  std::vector<std::pair<std::string, int>> sorted(counts.begin(), counts.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string text;
  for (const auto& [reason, count] : sorted) text += (text.empty() ? "" : ", ") + reason + " " + std::to_string(count);
  return text.empty() ? "none" : text;
}

/// Median of @p values (0 if empty).
double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
  return values[values.size() / 2];
}

void PrintTable(const Tally& tally, const std::vector<Report>& reports, int min_object_pixels) {
  const std::vector<Evaluated>& objects = tally.objects;
  double sum = 0;
  double sum_identity = 0;
  std::size_t good = 0;
  std::size_t bad = 0;
  for (const Evaluated& object : objects) {
    sum += object.od;
    sum_identity += object.od_identity;
    good += object.od < kGoodOd ? 1 : 0;
    bad += object.od > kBadOd ? 1 : 0;
  }
  const double n = static_cast<double>(std::max<std::size_t>(objects.size(), 1));
  std::printf("| synthesis deviation (OD vs ground truth, docs/synthesis.md) | |\n|---|---|\n");
  std::printf("| AR frames reported | %zu |\n", reports.size());
  std::printf("| objects evaluated (>= %d px in the virtual image) | %zu in %zu frames |\n", min_object_pixels,
              objects.size(), tally.frames_with_objects);
  if (!objects.empty()) {
    std::printf("| mean OD | %s |\n", Percent(sum / n).c_str());
    std::printf("| OD < 5 %% / OD > 10 %% | %s / %s |\n", Percent(good / n).c_str(), Percent(bad / n).c_str());
    std::printf("| mean OD, the frame's own estimate (objects) | %s |\n",
                MeanOd(objects, [](const Evaluated& e) { return e.source == ReportSource::SOURCE_ESTIMATED; }).c_str());
    std::printf("| mean OD, a fallback transform (objects) | %s |\n",
                MeanOd(objects, [](const Evaluated& e) {
                  return e.source == ReportSource::SOURCE_PREVIOUS_TRANSFORM || e.source == ReportSource::SOURCE_IDENTITY;
                }).c_str());
    std::printf("| mean OD of the same objects without registration (H = I) | %s |\n",
                Percent(sum_identity / n).c_str());
  }
  std::vector<double> matches;
  std::vector<double> on_objects;
  std::vector<double> for_the_fit;
  for (const Report& report : reports) {
    matches.push_back(report.matches);
    on_objects.push_back(report.on_objects);
    for_the_fit.push_back(report.for_the_fit);
  }
  std::printf("| median matches: the matcher's / on the objects (dropped) / for the fit | %.0f / %.0f / %.0f |\n",
              Median(matches), Median(on_objects), Median(for_the_fit));
  std::printf("| frames whose own estimate was rejected, by reason | %s |\n", RejectionCounts(reports).c_str());
  std::printf("| frames not evaluated: no object in view / no ground truth / no render pose / no instance image / "
              "no obstacles | %zu / %zu / %zu / %zu / %zu |\n",
              tally.no_object_in_view, tally.no_ground_truth, tally.no_render_pose, tally.no_instances,
              tally.no_obstacles);
}

}  // namespace

int BagSynthesisDeviation(const SynthesisDeviationCommand& command) {
  if (!std::filesystem::exists(command.bag)) {
    std::fprintf(stderr, "svr bag synthesis-deviation: no bag at %s\n", command.bag.c_str());
    return 2;
  }
  if (command.min_object_pixels < 1) {
    std::fprintf(stderr, "svr bag synthesis-deviation: --min-object-pixels must be >= 1, got %d\n",
                 command.min_object_pixels);
    return 2;
  }
  Recorded recorded;
  try {
    recorded = ReadBag(command.bag);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "svr bag synthesis-deviation: %s\n", error.what());
    return 1;
  }
  for (const auto& [topic, count] : recorded.decode_failures) {
    std::fprintf(stderr, "svr bag synthesis-deviation: %llu messages of %s did not decode, skipped\n",
                 static_cast<unsigned long long>(count), topic.c_str());
  }
  if (recorded.reports.empty()) {
    std::fprintf(stderr, "svr bag synthesis-deviation: the bag has no %s (was svr_synthesis running?)\n",
                 topics::kSynthesisReport);
    return 1;
  }
  if (!recorded.X_virtual_physical || recorded.truth.empty()) {
    std::fprintf(stderr,
                 "svr bag synthesis-deviation: the bag has no ground truth (%s and %s): only a simulated run "
                 "can be measured\n",
                 topics::kSimGroundTruthOdom, topics::kSimVirtualFromReal);
    return 1;
  }
  const sim::CameraConfig robot_camera = sim::RobotCamera();
  const geometry::CameraIntrinsics camera = recorded.camera_info.value_or(robot_camera);
  const Tally tally = Evaluate(recorded, camera, robot_camera.X_base_camera, command.min_object_pixels);
  PrintTable(tally, recorded.reports, command.min_object_pixels);
  return 0;
}

}  // namespace svr::cli
