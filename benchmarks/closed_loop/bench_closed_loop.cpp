// Closed-loop benchmark: the sensor gateway (sim source, every sensor on), the virtual world
// (passthrough colocation, virtual lidar and camera) and the expert policy as separate
// processes on a private domain, at real-time factor 1, in both worlds. It measures from
// outside, as any DDS participant could: achieved real-time factor (sim time from /clock
// against wall time), achieved rate of every stream, and per-stage latency from the
// writers' source timestamps (one machine, one clock).
//
//   svr_bench_closed_loop [--seconds 15] [--cil-model FILE] [--write-docs docs/benchmarks.md]
//
// With --cil-model the policy is the learned driver on the real camera image
// (deploy/config/policy.cil.yaml, --image-topic /svr/real/camera/image): the stage "real camera
// frame -> drive command" is then the learned policy's reaction time over DDS (issue target
// p99 <= 40 ms): per frame, the first command written after it (the cil node decides once per
// image; a frame it merged with the next counts up to that next decision, so the figure errs
// long).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "svr/base/cli.h"
#include "child_process.h"
#include "docs_section.h"
#include "latency.h"
#include "svr/base/time.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"

namespace {

namespace topics = svr::dds::topics;
using svr::bench::HeaderStampNs;
using svr::bench::Percentile;

struct Stream {
  std::string topic;
  std::string ros_type;
  std::uint64_t count = 0;
  std::int64_t first_stamp = -1;
  std::int64_t last_stamp = -1;
  std::map<std::int64_t, std::int64_t> sent_by_stamp;  // header stamp -> writer wall time
};

struct RunResult {
  std::string scenario;
  double wall_s = 0;
  double sim_s = 0;
  std::vector<Stream> streams;
  std::map<std::string, std::vector<double>> latencies_ms;  // stage -> samples
};

RunResult RunOnce(const std::string& source_dir, const std::string& binary_dir, const std::string& scenario,
                  double seconds, const std::string& cil_model) {
  RunResult result;
  result.scenario = scenario;
  const std::string scenario_path = source_dir + "/deploy/scenarios/" + scenario + ".yaml";
  svr::dds::NodeOptions options;
  options.name = "svr_bench_closed_loop";
  options.heartbeat_period = std::chrono::milliseconds(0);
  svr::dds::Node node(options);

  std::mutex mutex;
  const std::vector<std::pair<std::string, std::string>> watched = {
      {topics::kRealImu, "sensor_msgs/msg/Imu"},
      {topics::kRealLidar, "sensor_msgs/msg/PointCloud2"},
      {topics::kRealCameraImage, "sensor_msgs/msg/Image"},
      {topics::kRealWheelOdom, "nav_msgs/msg/Odometry"},
      {topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry"},
      {topics::kVirtualOdom, "nav_msgs/msg/Odometry"},
      {topics::kVirtualLidar, "sensor_msgs/msg/PointCloud2"},
      {topics::kVirtualCameraImage, "sensor_msgs/msg/Image"},
      {topics::kVirtualObstacles, "svr_msgs/msg/ObstacleArray"},
      {topics::kDriveCommand, "svr_msgs/msg/DriveCommand"},
  };
  std::vector<Stream> streams(watched.size());
  std::vector<std::unique_ptr<svr::dds::Subscription>> subscriptions;
  for (std::size_t i = 0; i < watched.size(); ++i) {
    streams[i].topic = watched[i].first;
    streams[i].ros_type = watched[i].second;
    const std::string dds_type = *svr::dds::DdsTypeNameFromRos(watched[i].second);
    subscriptions.push_back(node.CreateRawSubscription(
        watched[i].first, dds_type, svr::dds::TopicQos::Sensor(100),
        [&, i](const svr::dds::RawMessage& message, const svr::dds::MessageInfo& info) {
          const std::int64_t stamp = HeaderStampNs(message.bytes);
          std::lock_guard<std::mutex> lock(mutex);
          Stream& stream = streams[i];
          ++stream.count;
          if (stream.first_stamp < 0) stream.first_stamp = stamp;
          stream.last_stamp = stamp;
          stream.sent_by_stamp.emplace(stamp, info.source_timestamp_ns);
        }));
  }
  svr::bench::HeldStartClock clock;
  std::int64_t wall_first_ns = -1;
  std::int64_t wall_last_ns = 0;
  subscriptions.push_back(node.CreateRawSubscription(
      topics::kClock, *svr::dds::DdsTypeNameFromRos("rosgraph_msgs/msg/Clock"), svr::dds::TopicQos::Sensor(10),
      [&](const svr::dds::RawMessage& message, const svr::dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!clock.Tick(HeaderStampNs(message.bytes))) return;  // still the held start
        if (wall_first_ns < 0) wall_first_ns = svr::SteadyNowNs();
        wall_last_ns = svr::SteadyNowNs();
      }));

  const std::string logs = "/tmp/svr_bench_closed_loop_" + scenario;
  std::vector<pid_t> children;
  children.push_back(svr::bench::SpawnLogged({binary_dir + "/services/sensor_gateway/node/svr_sensor_gateway", "-c",
                            source_dir + "/deploy/config/sensor_gateway.yaml", "--scenario", scenario_path, "--rtf",
                            "1"},
                           logs + "_gateway.log"));
  children.push_back(svr::bench::SpawnLogged({binary_dir + "/services/virtual_world/node/svr_virtual_world", "-c",
                            source_dir + "/deploy/config/virtual_world.yaml", "--scenario", scenario_path},
                           logs + "_virtual_world.log"));
  std::vector<std::string> policy = {binary_dir + "/services/policy/node/svr_policy", "-c",
                                     source_dir + "/deploy/config/policy.yaml", "--scenario", scenario_path};
  if (!cil_model.empty()) {
    policy = {binary_dir + "/services/policy/node/svr_policy", "-c", source_dir + "/deploy/config/policy.cil.yaml",
              "--scenario", scenario_path, "--model", cil_model, "--image-topic", topics::kRealCameraImage};
  }
  children.push_back(svr::bench::SpawnLogged(policy, logs + "_policy.log"));
  std::cerr << "closed loop " << scenario << ": running " << seconds << " s of sim time (logs " << logs << "_*.log)\n";
  // Measure from the first commands on (the gateway holds its start until then).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(static_cast<int>(seconds * 3 + 60));
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::lock_guard<std::mutex> lock(mutex);
    if (clock.started() && clock.ElapsedS() >= seconds) break;
  }
  for (pid_t pid : children) svr::bench::StopChild(pid);
  subscriptions.clear();

  std::lock_guard<std::mutex> lock(mutex);
  result.sim_s = clock.ElapsedS();
  result.wall_s = wall_first_ns < 0 ? 0.0 : static_cast<double>(wall_last_ns - wall_first_ns) * 1e-9;
  result.streams = streams;
  auto stage = [&](const std::string& name, std::size_t from, std::size_t to) {
    for (const auto& [stamp, sent] : streams[to].sent_by_stamp) {
      const auto source = streams[from].sent_by_stamp.find(stamp);
      if (source != streams[from].sent_by_stamp.end()) {
        result.latencies_ms[name].push_back(static_cast<double>(sent - source->second) * 1e-6);
      }
    }
  };
  stage("ground truth -> virtual pose (passthrough)", 4, 5);
  stage("real scan -> virtual scan rendered", 1, 6);
  stage("real frame -> virtual frame rendered", 2, 7);
  if (!cil_model.empty()) {
    std::vector<std::int64_t> commands_sent;
    for (const auto& [stamp, sent] : streams[9].sent_by_stamp) commands_sent.push_back(sent);
    std::sort(commands_sent.begin(), commands_sent.end());
    for (const auto& [stamp, frame_sent] : streams[2].sent_by_stamp) {
      const auto next = std::upper_bound(commands_sent.begin(), commands_sent.end(), frame_sent);
      if (next == commands_sent.end()) continue;
      result.latencies_ms["real camera frame -> drive command (cil)"].push_back(static_cast<double>(*next - frame_sent) * 1e-6);
    }
  }
  // A drive command is stamped at the policy's tick; its pose is the newest before it.
  for (const auto& [stamp, sent] : streams[9].sent_by_stamp) {
    auto pose = streams[5].sent_by_stamp.upper_bound(stamp);
    if (pose == streams[5].sent_by_stamp.begin()) continue;
    --pose;
    result.latencies_ms["virtual pose -> drive command"].push_back(static_cast<double>(sent - pose->second) * 1e-6);
  }
  return result;
}

std::string Render(const std::vector<RunResult>& runs, const std::string& command, const std::string& cil_model) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << (cil_model.empty() ? "## Closed loop\n\n" : "## Closed loop, learned policy\n\n");
  out << "The sensor gateway (sim source: lidar Spinning16 at 20 Hz, IMU 200 Hz, camera 320x240 at 15 Hz, "
         "wheel odometry 50 Hz, ground truth 100 Hz), the virtual world (passthrough colocation, virtual lidar "
         "and camera rendered at every real stamp) and the expert policy as three processes on one machine, "
         "at real-time factor 1, observed by a fourth participant. "
      << (cil_model.empty() ? std::string()
                            : "The policy is the learned driver (" + cil_model +
                                  ") on the real camera image, one decision per frame. ")
      << "Rates are messages per simulated second; "
         "latencies are wall-clock differences of the writers' source timestamps for the same header stamp.\n\n";
  out << "Command: `" << command << "`\n\n";
  out << "| scenario | sim time | wall time | achieved real-time factor |\n|---|---|---|---|\n";
  for (const RunResult& run : runs) {
    out << "| " << run.scenario << " | " << run.sim_s << " s | " << run.wall_s << " s | "
        << (run.wall_s > 0 ? run.sim_s / run.wall_s : 0) << " |\n";
  }
  out << "\n| stream |";
  for (const RunResult& run : runs) out << " " << run.scenario << " (Hz) |";
  out << "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
  out << "\n";
  for (std::size_t s = 0; s < runs.front().streams.size(); ++s) {
    out << "| `" << runs.front().streams[s].topic << "` |";
    for (const RunResult& run : runs) {
      const Stream& stream = run.streams[s];
      const double span = static_cast<double>(stream.last_stamp - stream.first_stamp) * 1e-9;
      // Distinct stamps: the held start repeats its ground truth.
      const double distinct = static_cast<double>(stream.sent_by_stamp.size());
      out << " " << (span > 0 ? (distinct - 1) / span : 0) << " |";
    }
    out << "\n";
  }
  out << "\n| stage |";
  for (const RunResult& run : runs) out << " " << run.scenario << " p50 / p99 (ms) |";
  out << "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& [stage, ignored] : runs.front().latencies_ms) {
    (void)ignored;
    out << "| " << stage << " |";
    for (const RunResult& run : runs) {
      const auto found = run.latencies_ms.find(stage);
      if (found == run.latencies_ms.end()) {
        out << " - |";
      } else {
        out << " " << Percentile(found->second, 0.5) << " / " << Percentile(found->second, 0.99) << " |";
      }
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_closed_loop: rates, real-time factor and latency of the closed loop"};
  double seconds = 15;
  std::string docs;
  std::vector<std::string> scenarios = {"cut_in", "agx_cut_in"};
  app.add_option("--seconds", seconds, "simulated seconds per run")->check(CLI::Range(2.0, 600.0));
  app.add_option("--scenarios", scenarios, "scenario names under deploy/scenarios");
  std::string cil_model;
  app.add_option("--cil-model", cil_model, "drive with the learned policy (a model.pt) on the real camera image")
      ->check(CLI::ExistingFile);
  app.add_option("--write-docs", docs, "rewrite the '## Closed loop' section (with --cil-model: '## Closed loop, learned policy') of this markdown file");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  try {
    if (!docs.empty()) svr::bench::CheckDocsWritable(docs);
    std::mt19937 random(static_cast<unsigned>(::getpid()));
    ::setenv("SVR_DOMAIN_ID", std::to_string(100 + random() % 100).c_str(), 1);
    std::vector<RunResult> runs;
    for (const std::string& scenario : scenarios) {
      runs.push_back(RunOnce(SVR_SOURCE_DIR, SVR_BINARY_DIR, scenario, seconds,
                             cil_model.empty() ? "" : std::filesystem::absolute(cil_model).string()));
    }
    const std::string table = Render(runs, svr::bench::CommandLine(argc, argv), cil_model);
    std::cout << table;
    if (!docs.empty()) svr::bench::WriteDocsSection(docs, table);
  } catch (const std::exception& error) {
    std::cerr << "svr_bench_closed_loop: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
