#include "plot_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "svr/base/config.h"
#include "svr/dds/cdr.h"
#include "svr/dds/topics.h"
#include "svr/geometry/so3.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_reader.h"
#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/world_loader.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"
#include "svr_msgs/msg/ScenarioStatePubSubTypes.h"
#include "bag_poses.h"
#include "top_down_map.h"

namespace svr::cli {
namespace {

namespace fs = std::filesystem;
namespace topics = dds::topics;

/// Largest stamp difference of a twin pose and the true pose it is compared with. Ground truth
/// comes at 100 Hz, so the nearest one is at most 5 ms away; 10 ms tolerates one lost sample.
constexpr std::int64_t kMaxPairingGapNs = 10'000'000;
/// Smallest side of the picture's window, m: a robot that barely moved still shows its lane.
constexpr double kMinWindowM = 4.0;

// Colours (BGR) of the paths and of their legend entries.
const cv::Scalar kTruthBgr(60, 170, 60);
const cv::Scalar kTwinBgr(220, 120, 30);
const cv::Scalar kAgentBgr(40, 40, 210);

struct AgentTrack {
  std::vector<Eigen::Vector2d> path;  ///< box centre, virtual world frame
  vehicle::Footprint last;
};

/// What the bag says about the run.
struct Recorded {
  std::vector<StampedPose> truth;  ///< X_physical_base, from /svr/sim/ground_truth/odom
  std::optional<Eigen::Isometry3d> X_virtual_physical;
  std::vector<StampedPose> twin;   ///< X_virtual_base, from /svr/coloc/virtual_odom
  std::map<std::string, AgentTrack> agents;
  std::uint64_t obstacle_messages = 0;
  std::map<std::string, std::uint64_t> decode_failures;  ///< per topic
  std::string scenario;  ///< from the last ScenarioState ("" if none)
  std::string world;
  double scenario_time_s = 0;
};

Recorded ReadBag(const std::string& path) {
  const std::map<std::string, std::string> types = {
      {topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry"},
      {topics::kSimVirtualFromReal, "geometry_msgs/msg/TransformStamped"},
      {topics::kVirtualOdom, "nav_msgs/msg/Odometry"},
      {topics::kVirtualObstacles, "svr_msgs/msg/ObstacleArray"},
      {topics::kScenarioState, "svr_msgs/msg/ScenarioState"},
  };
  Recorded recorded;
  recorded.decode_failures = ReadTopics(path, types, [&recorded](const bag::BagMessage& message) {
    const std::string& topic = message.topic;
    bool decoded = false;
    if (topic == topics::kSimGroundTruthOdom || topic == topics::kVirtualOdom) {
      nav_msgs::msg::Odometry odom;
      if ((decoded = dds::DecodeCdr<nav_msgs::msg::OdometryPubSubType>(message.serialized, odom))) {
        AppendPose(topic == topics::kVirtualOdom ? recorded.twin : recorded.truth, odom);
      }
    } else if (topic == topics::kSimVirtualFromReal) {
      geometry_msgs::msg::TransformStamped offset;
      if ((decoded = dds::DecodeCdr<geometry_msgs::msg::TransformStampedPubSubType>(message.serialized, offset))) {
        // header.frame_id virtual_world, child physical_world: X_virtual_physical.
        recorded.X_virtual_physical = msgs::ToEigen(offset.transform());
      }
    } else if (topic == topics::kVirtualObstacles) {
      svr_msgs::msg::ObstacleArray array;
      if ((decoded = dds::DecodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(message.serialized, array))) {
        ++recorded.obstacle_messages;
        for (const svr_msgs::msg::Obstacle& obstacle : array.obstacles()) {
          const Eigen::Isometry3d X_virtual_box = msgs::ToEigen(obstacle.pose());
          AgentTrack& track = recorded.agents[obstacle.id()];
          const Eigen::Vector2d center = X_virtual_box.translation().head<2>();
          if (track.path.empty() || (center - track.path.back()).norm() > 1e-4) track.path.push_back(center);
          track.last.center = center;
          track.last.yaw = geometry::YawOf(X_virtual_box.linear());
          track.last.half_length = obstacle.size().x() / 2;
          track.last.half_width = obstacle.size().y() / 2;
        }
      }
    } else if (topic == topics::kScenarioState) {
      svr_msgs::msg::ScenarioState state;
      if ((decoded = dds::DecodeCdr<svr_msgs::msg::ScenarioStatePubSubType>(message.serialized, state))) {
        recorded.scenario = state.scenario();
        recorded.world = state.world();
        recorded.scenario_time_s = state.scenario_time();
      }
    }
    return decoded;
  });
  return recorded;
}

double PathLength(const std::vector<Eigen::Vector2d>& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

std::vector<Eigen::Vector2d> Positions(const std::vector<StampedPose>& poses, const Eigen::Isometry3d& X_frame) {
  std::vector<Eigen::Vector2d> path;
  for (const StampedPose& pose : poses) path.push_back((X_frame * pose.X).translation().head<2>());
  return path;
}

struct Gap {
  std::size_t pairs = 0;
  double mean_m = 0;
  double max_m = 0;
};

/// The twin's 2-D distance to the true pose of the nearest stamp (within kMaxPairingGapNs).
Gap TwinGap(const std::vector<StampedPose>& twin, const std::vector<StampedPose>& truth_virtual) {
  Gap gap;
  double sum = 0;
  for (const StampedPose& pose : twin) {
    const auto after = std::lower_bound(truth_virtual.begin(), truth_virtual.end(), pose.t_ns,
                                        [](const StampedPose& s, std::int64_t t) { return s.t_ns < t; });
    const StampedPose* nearest = nullptr;
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (auto it : {after, after == truth_virtual.begin() ? truth_virtual.end() : std::prev(after)}) {
      if (it == truth_virtual.end()) continue;
      const std::int64_t dt = std::abs(it->t_ns - pose.t_ns);
      if (dt < best) {
        best = dt;
        nearest = &*it;
      }
    }
    if (nearest == nullptr || best > kMaxPairingGapNs) continue;
    const double d = (pose.X.translation().head<2>() - nearest->X.translation().head<2>()).norm();
    sum += d;
    gap.max_m = std::max(gap.max_m, d);
    ++gap.pairs;
  }
  gap.mean_m = gap.pairs > 0 ? sum / static_cast<double>(gap.pairs) : 0.0;
  return gap;
}

/// @p map with a white band above it holding the caption and a legend (swatch + text per line).
cv::Mat WithLegend(const cv::Mat& map, const std::string& caption,
                   const std::vector<std::pair<cv::Scalar, std::string>>& legend) {
  constexpr int kLine = 20;
  constexpr double kFont = 0.45;
  int width = map.cols;
  for (const auto& [color, text] : legend) {
    (void)color;
    width = std::max(width, 40 + cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, kFont, 1, nullptr).width + 10);
  }
  width = std::max(width, 10 + cv::getTextSize(caption, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, nullptr).width + 10);
  const int band = kLine * static_cast<int>(legend.size() + 1) + 10;
  cv::Mat out(band + map.rows, width, CV_8UC3, cv::Scalar(255, 255, 255));
  map.copyTo(out(cv::Rect(0, band, map.cols, map.rows)));
  const cv::Scalar ink(20, 20, 20);
  cv::putText(out, caption, {10, kLine}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const int y = kLine * static_cast<int>(i + 2);
    cv::line(out, {10, y - 5}, {32, y - 5}, legend[i].first, 3, cv::LINE_AA);
    cv::putText(out, legend[i].second, {40, y}, cv::FONT_HERSHEY_SIMPLEX, kFont, ink, 1, cv::LINE_AA);
  }
  return out;
}

/// A 1 m scale bar in the map's lower left corner.
void DrawScaleBar(cv::Mat& map, double pixels_per_metre) {
  const int length = static_cast<int>(std::lround(pixels_per_metre));
  if (length + 20 > map.cols || map.rows < 30) return;
  const cv::Point a(10, map.rows - 12);
  const cv::Point b(10 + length, map.rows - 12);
  cv::line(map, a, b, cv::Scalar(255, 255, 255), 5);
  cv::line(map, a, b, cv::Scalar(20, 20, 20), 2);
  cv::putText(map, "1 m", {10, map.rows - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
  cv::putText(map, "1 m", {10, map.rows - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
}

void Validate(const PlotTrajectoryCommand& command) {
  if (!fs::exists(command.bag)) throw std::invalid_argument("bag '" + command.bag + "' does not exist");
  if (!fs::is_regular_file(command.world)) throw std::invalid_argument("world '" + command.world + "' is not a file");
  if (!(command.pixels_per_metre > 0 && command.pixels_per_metre <= 400)) {
    throw std::invalid_argument("--pixels-per-metre must be in (0, 400], got " + std::to_string(command.pixels_per_metre));
  }
  if (!(command.margin_m >= 0 && command.margin_m <= 100)) {
    throw std::invalid_argument("--margin must be in [0, 100] m, got " + std::to_string(command.margin_m));
  }
  if (fs::path(command.out).extension() != ".png") {
    throw std::invalid_argument("--out '" + command.out + "' must name a .png file");
  }
}

/// One trace file: its pieces of path between put-backs.
struct Trace {
  std::string name;
  std::vector<std::vector<Eigen::Vector2d>> pieces;
  std::vector<Eigen::Vector2d> put_backs;
  double progress_m = 0;
};

constexpr const char* kTraceHeader = "t_s,x_m,y_m,yaw_rad,speed_mps,progress_m,command,steer,throttle,brake,placed";
constexpr int kTraceFields = 11;

Trace ReadTrace(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("trace '" + path + "' cannot be read");
  std::string line;
  if (!std::getline(in, line) || line != kTraceHeader) {
    throw std::invalid_argument("'" + path + "' is not a run trace: its first line is not " + kTraceHeader);
  }
  Trace trace;
  trace.name = fs::path(path).stem().string();
  trace.pieces.emplace_back();
  for (int row = 2; std::getline(in, line); ++row) {
    std::vector<double> v;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) {
      char* end = nullptr;
      const double value = std::strtod(field.c_str(), &end);
      if (end == field.c_str() || *end != '\0' || !std::isfinite(value)) {
        throw std::invalid_argument(path + " line " + std::to_string(row) + ": '" + field + "' is not a finite number");
      }
      v.push_back(value);
    }
    if (static_cast<int>(v.size()) != kTraceFields) {
      throw std::invalid_argument(path + " line " + std::to_string(row) + ": " + std::to_string(v.size()) +
                                  " fields, expected " + std::to_string(kTraceFields));
    }
    const Eigen::Vector2d p(v[1], v[2]);
    trace.pieces.back().push_back(p);
    if (v[10] != 0) {  // picked up here: the path goes on where it was set down
      trace.put_backs.push_back(p);
      trace.pieces.emplace_back();
    }
    trace.progress_m = std::max(trace.progress_m, v[5]);
  }
  return trace;
}

}  // namespace

int PlotRuns(const PlotRunsCommand& command) {
  world::World world;
  std::vector<Trace> traces;
  try {
    if (!fs::is_regular_file(command.world)) throw std::invalid_argument("world '" + command.world + "' is not a file");
    if (!(command.pixels_per_metre > 0 && command.pixels_per_metre <= 400)) {
      throw std::invalid_argument("--pixels-per-metre must be in (0, 400], got " + std::to_string(command.pixels_per_metre));
    }
    if (fs::path(command.out).extension() != ".png") throw std::invalid_argument("--out '" + command.out + "' must name a .png file");
    world = world::LoadWorld(command.world);
    for (const std::string& path : command.traces) traces.push_back(ReadTrace(path));
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr plot-runs: %s\n", error.what());
    return 2;
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "svr plot-runs: %s\n", error.what());
    return 2;
  }
  // Distinct hues, BGR.
  const cv::Scalar palette[] = {{200, 110, 30}, {40, 40, 210}, {60, 170, 60}, {30, 150, 230}, {170, 60, 170},
                                {150, 150, 40}, {90, 90, 90},  {20, 90, 160}};
  MapOverlay overlay;
  std::vector<std::pair<cv::Scalar, std::string>> legend;
  std::vector<Eigen::Vector2d> all;
  for (std::size_t i = 0; i < traces.size(); ++i) {
    const cv::Scalar colour = palette[i % std::size(palette)];
    for (const auto& piece : traces[i].pieces) {
      if (piece.empty()) continue;
      overlay.paths.push_back({piece, colour, 0.03});
      all.insert(all.end(), piece.begin(), piece.end());
    }
    for (const Eigen::Vector2d& p : traces[i].put_backs) {  // a cross, 0.15 m
      overlay.paths.push_back({{p + Eigen::Vector2d(-0.1, -0.1), p + Eigen::Vector2d(0.1, 0.1)}, colour, 0.03});
      overlay.paths.push_back({{p + Eigen::Vector2d(-0.1, 0.1), p + Eigen::Vector2d(0.1, -0.1)}, colour, 0.03});
    }
    char text[200];
    std::snprintf(text, sizeof text, "%s: %.1f m, %zu put-back%s (x)", traces[i].name.c_str(), traces[i].progress_m,
                  traces[i].put_backs.size(), traces[i].put_backs.size() == 1 ? "" : "s");
    legend.push_back({colour, text});
  }
  // The window: around every run with a metre to spare, or the whole world for traces without points.
  auto [low, high] = ContentBounds(world);
  if (!all.empty()) {
    low = high = all.front();
    for (const Eigen::Vector2d& p : all) {
      low = low.cwiseMin(p);
      high = high.cwiseMax(p);
    }
    low -= Eigen::Vector2d::Constant(1.0);
    high += Eigen::Vector2d::Constant(1.0);
  }
  const Eigen::Vector2d size = (high - low).cwiseMax(Eigen::Vector2d::Constant(kMinWindowM));
  const double ppm = command.pixels_per_metre;
  cv::Mat map = CropTopDown(DrawTopDown(world, overlay, ppm), world, (low + high) / 2, size.x(), size.y(), ppm);
  if (map.empty()) {
    std::fprintf(stderr, "svr plot-runs: the runs lie outside the world's ground square\n");
    return 1;
  }
  DrawScaleBar(map, ppm);
  const cv::Mat picture =
      WithLegend(map, std::to_string(traces.size()) + " runs on " + world.name + " (x right, y up)", legend);
  if (fs::path(command.out).has_parent_path()) fs::create_directories(fs::path(command.out).parent_path());
  if (!cv::imwrite(command.out, picture)) {
    std::fprintf(stderr, "svr plot-runs: cannot write %s\n", command.out.c_str());
    return 1;
  }
  std::printf("wrote %s (%d x %d px, %zu runs)\n", command.out.c_str(), picture.cols, picture.rows, traces.size());
  return 0;
}

int BagPlotTrajectory(const PlotTrajectoryCommand& command) {
  world::World world;
  Recorded recorded;
  try {
    Validate(command);
    world = world::LoadWorld(command.world);
    recorded = ReadBag(command.bag);
    if (!recorded.world.empty() && recorded.world != world.name) {
      throw std::invalid_argument("the bag's scenario " + recorded.scenario + " ran on the world '" + recorded.world +
                                  "', but --world " + command.world + " is '" + world.name + "'");
    }
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr bag plot-trajectory: %s\n", error.what());
    return 2;
  } catch (const ConfigError& error) {  // the world file does not load
    std::fprintf(stderr, "svr bag plot-trajectory: %s\n", error.what());
    return 2;
  }

  const bool truth_mapped = !recorded.truth.empty() && recorded.X_virtual_physical.has_value();
  if (recorded.twin.empty() && !truth_mapped) {
    const std::string why = recorded.truth.empty() ? "" : std::string(", and no ") + topics::kSimVirtualFromReal +
                                                              " to map the ground truth into the virtual world";
    std::fprintf(stderr, "svr bag plot-trajectory: nothing to draw: %s has no %s poses%s\n", command.bag.c_str(),
                 topics::kVirtualOdom, why.c_str());
    return 1;
  }

  MapOverlay overlay;
  overlay.time_s = recorded.scenario_time_s;  // traffic lights as they were at the end
  std::vector<std::pair<cv::Scalar, std::string>> legend;
  std::vector<Eigen::Vector2d> truth_path;
  std::vector<Eigen::Vector2d> twin_path = Positions(recorded.twin, Eigen::Isometry3d::Identity());
  std::vector<StampedPose> truth_virtual;
  if (truth_mapped) {
    for (const StampedPose& pose : recorded.truth) truth_virtual.push_back({pose.t_ns, *recorded.X_virtual_physical * pose.X});
    truth_path = Positions(truth_virtual, Eigen::Isometry3d::Identity());
  }
  std::vector<Eigen::Vector2d> all;  // every point drawn, for the window
  for (const auto& [id, track] : recorded.agents) {
    overlay.paths.push_back({track.path, kAgentBgr, 0.02});
    overlay.agents.push_back(track.last);
    all.insert(all.end(), track.path.begin(), track.path.end());
  }
  if (!truth_path.empty()) {
    overlay.paths.push_back({truth_path, kTruthBgr, 0.08});  // wide, under the twin's: a halo where they coincide
    all.insert(all.end(), truth_path.begin(), truth_path.end());
  }
  if (!twin_path.empty()) {
    overlay.paths.push_back({twin_path, kTwinBgr, 0.02});
    all.insert(all.end(), twin_path.begin(), twin_path.end());
    const StampedPose& last = recorded.twin.back();
    vehicle::VehicleState state;
    state.x = last.X.translation().x();
    state.y = last.X.translation().y();
    state.yaw = geometry::YawOf(last.X.linear());
    overlay.egos.push_back(vehicle::FootprintOf(state, vehicle::VehicleParams()));
  }
  legend.push_back({kTruthBgr, truth_mapped ? "robot, ground truth (mapped into the virtual world)"
                                            : "robot, ground truth: not in the bag"});
  legend.push_back({kTwinBgr, recorded.twin.empty() ? "twin: not in the bag" : "twin (colocation's virtual pose)"});
  legend.push_back({kAgentBgr, "virtual agents (" + std::to_string(recorded.agents.size()) + "), last pose boxed"});

  Eigen::Vector2d lo = all.front(), hi = all.front();
  for (const Eigen::Vector2d& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo -= Eigen::Vector2d::Constant(command.margin_m);
  hi += Eigen::Vector2d::Constant(command.margin_m);
  const Eigen::Vector2d center = (lo + hi) / 2;
  const Eigen::Vector2d size = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(kMinWindowM));
  const double ppm = command.pixels_per_metre;
  cv::Mat map = CropTopDown(DrawTopDown(world, overlay, ppm), world, center, size.x(), size.y(), ppm);
  if (map.empty()) {
    std::fprintf(stderr, "svr bag plot-trajectory: the paths lie outside the world's %.1f m ground square\n",
                 world.ground_size_m);
    return 1;
  }
  DrawScaleBar(map, ppm);
  char caption[256];
  std::snprintf(caption, sizeof(caption), "%s on %s, %.1f s, virtual world frame (x right, y up)",
                recorded.scenario.empty() ? fs::path(command.bag).filename().c_str() : recorded.scenario.c_str(),
                world.name.c_str(), recorded.scenario_time_s);
  const cv::Mat picture = WithLegend(map, caption, legend);
  if (fs::path(command.out).has_parent_path()) fs::create_directories(fs::path(command.out).parent_path());
  if (!cv::imwrite(command.out, picture)) throw std::runtime_error("cannot write " + command.out);

  std::printf("wrote %s (%d x %d px, %.0f px/m)\n", command.out.c_str(), picture.cols, picture.rows, ppm);
  if (truth_mapped) {
    std::printf("  robot, ground truth  %-36s %6zu poses, %.2f m (mapped by %s)\n", topics::kSimGroundTruthOdom,
                recorded.truth.size(), PathLength(truth_path), topics::kSimVirtualFromReal);
  } else {
    std::printf("  robot, ground truth  %-36s %6zu poses, not drawn: %s\n", topics::kSimGroundTruthOdom,
                recorded.truth.size(),
                recorded.truth.empty() ? "not in the bag"
                                       : (std::string("no ") + topics::kSimVirtualFromReal + " to map it").c_str());
  }
  std::printf("  twin                 %-36s %6zu poses, %.2f m\n", topics::kVirtualOdom, recorded.twin.size(),
              PathLength(twin_path));
  std::printf("  virtual agents       %-36s %6llu messages, %zu agents", topics::kVirtualObstacles,
              static_cast<unsigned long long>(recorded.obstacle_messages), recorded.agents.size());
  for (const auto& [id, track] : recorded.agents) std::printf(", %s %.2f m", id.c_str(), PathLength(track.path));
  std::printf("\n");
  if (truth_mapped && !recorded.twin.empty()) {
    const Gap gap = TwinGap(recorded.twin, truth_virtual);
    if (gap.pairs > 0) {
      std::printf("  twin - ground truth: 2-D position gap mean %.3f m, max %.3f m (%zu twin poses with a true pose "
                  "within %lld ms)\n",
                  gap.mean_m, gap.max_m, gap.pairs, static_cast<long long>(kMaxPairingGapNs / 1'000'000));
    } else {
      std::printf("  twin - ground truth: no twin pose has a true pose within %lld ms\n",
                  static_cast<long long>(kMaxPairingGapNs / 1'000'000));
    }
  }
  for (const auto& [topic, count] : recorded.decode_failures) {
    std::printf("  %s: %llu message%s did not decode (skipped)\n", topic.c_str(), static_cast<unsigned long long>(count),
                count == 1 ? "" : "s");
  }
  return 0;
}

}  // namespace svr::cli
