// Two-host latency benchmark (issue 8): the closed loop with the robot's services (sensor
// gateway in sim, policy) in one network namespace and the workstation's (virtual world,
// synthesis, recorder) in another, joined by a veth pair, all on deploy/fastdds/two_hosts.xml; and, for
// comparison, the same services on one host with deploy/fastdds/single_host.xml. A probe
// participant on each side (this program re-executed inside the namespace) logs the writer's
// source timestamp and its own reception timestamp of every sample; one machine has one
// clock, so differences across namespaces are one-way latencies.
//
//   svr_bench_two_hosts [--seconds 15] [--write-docs docs/benchmarks.md]   (as root)
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "svr/base/cli.h"
#include "child_process.h"
#include "docs_section.h"
#include "latency.h"
#include "svr/base/shutdown.h"
#include "svr/dds/node.h"
#include "svr/dds/topic_names.h"
#include "svr/dds/topics.h"

namespace {

namespace topics = svr::dds::topics;
using svr::bench::HeaderStampNs;
using svr::bench::Percentile;

// What the probes log; the index is the CSV's first column.
const std::vector<std::pair<std::string, std::string>> kWatched = {
    {topics::kRealCameraImage, "sensor_msgs/msg/Image"},        // 0: robot -> workstation
    {topics::kRealLidar, "sensor_msgs/msg/PointCloud2"},        // 1: robot -> workstation
    {topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry"},     // 2: robot -> workstation
    {topics::kVirtualOdom, "nav_msgs/msg/Odometry"},            // 3: workstation -> robot
    {topics::kVirtualCameraImage, "sensor_msgs/msg/Image"},     // 4: workstation -> robot
    {topics::kDriveCommand, "svr_msgs/msg/DriveCommand"},       // 5: robot (policy -> gateway)
    {topics::kArCameraImage, "sensor_msgs/msg/Image"},          // 6: workstation -> robot (the real frame's stamp)
};
enum Watched { kCamera = 0, kLidar, kTruth, kPose, kVirtualCamera, kCommand, kAr };

struct Sample {
  std::int64_t stamp = 0;     // header stamp (sim time)
  std::int64_t sent = 0;      // writer's source timestamp
  std::int64_t received = 0;  // this probe's reception timestamp
};
using Log = std::vector<std::vector<Sample>>;  // per watched topic

/// Probe mode: log every watched sample until `seconds` of sim time passed on /clock after
/// the gateway's held start, or SIGTERM; then write the CSV.
int Probe(const std::string& out, double seconds) {
  svr::ShutdownSignal shutdown;
  svr::dds::NodeOptions options;
  options.name = "svr_bench_two_hosts_probe";
  options.heartbeat_period = std::chrono::milliseconds(0);
  svr::dds::Node node(options);
  std::mutex mutex;
  Log log(kWatched.size());
  std::vector<std::unique_ptr<svr::dds::Subscription>> subscriptions;
  for (std::size_t i = 0; i < kWatched.size(); ++i) {
    subscriptions.push_back(node.CreateRawSubscription(
        kWatched[i].first, *svr::dds::DdsTypeNameFromRos(kWatched[i].second), svr::dds::TopicQos::Sensor(100),
        [&, i](const svr::dds::RawMessage& message, const svr::dds::MessageInfo& info) {
          std::lock_guard<std::mutex> lock(mutex);
          log[i].push_back({HeaderStampNs(message.bytes), info.source_timestamp_ns, info.reception_timestamp_ns});
        }));
  }
  svr::bench::HeldStartClock clock;
  subscriptions.push_back(node.CreateRawSubscription(
      topics::kClock, *svr::dds::DdsTypeNameFromRos("rosgraph_msgs/msg/Clock"), svr::dds::TopicQos::Sensor(10),
      [&](const svr::dds::RawMessage& message, const svr::dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        clock.Tick(HeaderStampNs(message.bytes));
      }));
  while (!shutdown.WaitFor(std::chrono::milliseconds(100))) {
    std::lock_guard<std::mutex> lock(mutex);
    if (clock.started() && clock.ElapsedS() >= seconds) break;
  }
  subscriptions.clear();
  std::ofstream csv(out);
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < log.size(); ++i) {
    for (const Sample& s : log[i]) csv << i << "," << s.stamp << "," << s.sent << "," << s.received << "\n";
  }
  return csv ? 0 : 1;
}

Log ReadLog(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("no probe log " + path + " (see the probe's .log beside it)");
  Log log(kWatched.size());
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::size_t i = 0;
    Sample s;
    char comma = 0;
    if (fields >> i >> comma >> s.stamp >> comma >> s.sent >> comma >> s.received && i < log.size()) {
      log[i].push_back(s);
    }
  }
  return log;
}

std::vector<double> OneWayMs(const std::vector<Sample>& samples) {
  std::vector<double> out;
  for (const Sample& s : samples) out.push_back(static_cast<double>(s.received - s.sent) * 1e-6);
  return out;
}

struct LayoutResult {
  std::string name;
  std::map<std::string, std::vector<double>> latencies_ms;
  std::map<std::string, std::string> counts;  // path -> "received / sent"
  double link_mb = -1;
  std::string synthesis_summary;  // from svr_synthesis's own table at exit
};

const std::vector<std::string> kPaths = {
    "real camera frame, gateway -> workstation",
    "real lidar cloud, gateway -> workstation",
    "ground truth, gateway -> virtual world's host",
    "virtual pose, virtual world -> robot",
    "virtual camera image, virtual world -> robot",
    "AR image, synthesis -> robot",
    "drive command, policy -> gateway (same host)",
    "**real camera frame -> drive command** (through the workstation's pose)",
    "**real camera frame -> AR image at the robot** (through synthesis)",
    "real camera frame -> AR image -> next drive command at the gateway",
};

/// The end-to-end path of today's loop: a camera frame (stamp t, written at S) -> the first
/// virtual pose with stamp >= t reaching the robot -> the first drive command the policy writes
/// after that -> its arrival at the robot's gateway side. Latency = that arrival - S.
std::vector<double> EndToEndMs(const Log& robot) {
  std::vector<Sample> poses = robot[kPose];
  std::vector<Sample> commands = robot[kCommand];
  std::sort(poses.begin(), poses.end(), [](const Sample& a, const Sample& b) { return a.stamp < b.stamp; });
  std::sort(commands.begin(), commands.end(), [](const Sample& a, const Sample& b) { return a.sent < b.sent; });
  std::vector<double> out;
  for (const Sample& frame : robot[kCamera]) {
    const auto pose = std::lower_bound(poses.begin(), poses.end(), frame.stamp,
                                       [](const Sample& s, std::int64_t t) { return s.stamp < t; });
    if (pose == poses.end()) continue;
    const auto command = std::lower_bound(commands.begin(), commands.end(), pose->received,
                                          [](const Sample& s, std::int64_t t) { return s.sent < t; });
    if (command == commands.end()) continue;
    out.push_back(static_cast<double>(command->received - frame.sent) * 1e-6);
  }
  return out;
}

/// Through synthesis, per camera frame (stamp t, written at S) whose AR image (stamp t, the
/// real frame's header) reached the robot at A: A - S (@p to_ar); and, to the first drive
/// command the policy wrote at or after A, that command's arrival at the robot's probe - S
/// (@p to_command). The expert does not read the image: the second is the AR image's latency
/// plus the wait for the 20 Hz policy's next tick, what an image-driven policy would see at
/// least, before its own inference time.
void ArLatencyMs(const Log& robot, std::vector<double>& to_ar, std::vector<double>& to_command) {
  std::map<std::int64_t, std::int64_t> camera_sent;  // stamp -> S
  for (const Sample& frame : robot[kCamera]) camera_sent.emplace(frame.stamp, frame.sent);
  std::vector<Sample> commands = robot[kCommand];
  std::sort(commands.begin(), commands.end(), [](const Sample& a, const Sample& b) { return a.sent < b.sent; });
  for (const Sample& ar : robot[kAr]) {
    const auto frame = camera_sent.find(ar.stamp);
    if (frame == camera_sent.end()) continue;
    to_ar.push_back(static_cast<double>(ar.received - frame->second) * 1e-6);
    const auto command = std::lower_bound(commands.begin(), commands.end(), ar.received,
                                          [](const Sample& s, std::int64_t t) { return s.sent < t; });
    if (command != commands.end()) to_command.push_back(static_cast<double>(command->received - frame->second) * 1e-6);
  }
}

/// "220 AR frames (31 with a fallback transform), mean 24.10 ms per frame" from svr_synthesis's
/// summary table in @p log ("| AR frames | 220 (31 with a fallback transform) |", "| mean time
/// per AR frame | 24.1 ms |"), "" if it has none (e.g. the process died).
std::string SynthesisSummary(const std::string& log) {
  std::ifstream in(log);
  std::string line;
  long frames = -1, fallbacks = -1;
  double mean_ms = -1;
  while (std::getline(in, line)) {
    std::sscanf(line.c_str(), "| AR frames | %ld (%ld with a fallback transform) |", &frames, &fallbacks);
    std::sscanf(line.c_str(), "| mean time per AR frame | %lf ms |", &mean_ms);
  }
  if (frames < 0 || fallbacks < 0 || mean_ms < 0) return "";
  char text[160];
  std::snprintf(text, sizeof(text), "%ld AR frames (%ld with a fallback transform), mean %.2f ms per frame", frames,
                fallbacks, mean_ms);
  return text;
}

std::string Run(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run " + command);
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  if (::pclose(pipe) != 0) throw std::runtime_error("`" + command + "` failed: " + output);
  return output;
}

/// Robot and workstation namespaces joined by a veth pair (as integration_two_hosts_test).
struct Namespaces {
  std::string robot, workstation, robot_link, workstation_link;
  Namespaces() {
    const std::string pid = std::to_string(::getpid());
    robot = "svr-robot-" + pid;
    workstation = "svr-ws-" + pid;
    robot_link = "svrr" + pid;
    workstation_link = "svrw" + pid;
    Run("ip netns add " + robot);
    Run("ip netns add " + workstation);
    Run("ip link add " + robot_link + " type veth peer name " + workstation_link);
    Run("ip link set " + robot_link + " netns " + robot);
    Run("ip link set " + workstation_link + " netns " + workstation);
    Run("ip -n " + robot + " addr add 10.77.0.1/24 dev " + robot_link);
    Run("ip -n " + workstation + " addr add 10.77.0.2/24 dev " + workstation_link);
    for (const auto& [ns, link] : {std::pair{robot, robot_link}, std::pair{workstation, workstation_link}}) {
      Run("ip -n " + ns + " link set lo up");
      Run("ip -n " + ns + " link set " + link + " up");
      Run("ip -n " + ns + " route add 224.0.0.0/4 dev " + link);  // multicast discovery
    }
  }
  ~Namespaces() {
    std::system(("ip netns del " + robot + " 2>/dev/null").c_str());
    std::system(("ip netns del " + workstation + " 2>/dev/null").c_str());
  }
  double WorkstationRxMb() const {
    return std::stod(Run("ip netns exec " + workstation + " cat /sys/class/net/" + workstation_link +
                         "/statistics/rx_bytes")) * 1e-6;
  }
};

LayoutResult RunLayout(bool two_hosts, double seconds, const std::string& self) {
  const std::string src = SVR_SOURCE_DIR;
  const std::string bin = SVR_BINARY_DIR;
  LayoutResult result;
  result.name = two_hosts ? "two hosts" : "one host";
  std::unique_ptr<Namespaces> net;
  if (two_hosts) net = std::make_unique<Namespaces>();
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE",
           (src + "/deploy/fastdds/" + (two_hosts ? "two_hosts.xml" : "single_host.xml")).c_str(), 1);
  std::string ip = Run("command -v ip");
  ip = ip.substr(0, ip.find('\n'));
  auto in = [&](const std::string& ns, std::vector<std::string> args) {
    if (!net) return args;
    std::vector<std::string> argv = {ip, "netns", "exec", ns};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  };
  const std::string robot = net ? net->robot : "";
  const std::string ws = net ? net->workstation : "";
  const std::string tmp = "/tmp/svr_bench_two_hosts_" + std::to_string(::getpid()) + (two_hosts ? "_two" : "_one");
  std::system(("rm -rf " + tmp + " && mkdir -p " + tmp).c_str());
  const std::string scenario = src + "/deploy/scenarios/cut_in.yaml";
  const std::string probe_seconds = std::to_string(seconds);
  std::vector<pid_t> probes;
  std::vector<pid_t> services;
  probes.push_back(svr::bench::SpawnLogged(in(robot, {self, "--probe", tmp + "/robot.csv", "--seconds", probe_seconds}),
                                           tmp + "/probe_robot.log"));
  probes.push_back(svr::bench::SpawnLogged(in(ws, {self, "--probe", tmp + "/ws.csv", "--seconds", probe_seconds}),
                                           tmp + "/probe_ws.log"));
  // The workstation records the robot's streams, as it will in use (renders stay local).
  services.push_back(svr::bench::SpawnLogged(
      in(ws, {bin + "/services/recorder/node/svr_recorder", "--all", "--exclude", "^/svr/virtual/.*", "-o",
              tmp + "/bag"}),
      tmp + "/recorder.log"));
  services.push_back(svr::bench::SpawnLogged(
      in(robot, {bin + "/services/sensor_gateway/node/svr_sensor_gateway", "-c",
                 src + "/deploy/config/sensor_gateway.yaml", "--scenario", scenario}),
      tmp + "/gateway.log"));
  services.push_back(svr::bench::SpawnLogged(
      in(robot, {bin + "/services/policy/node/svr_policy", "-c", src + "/deploy/config/policy.yaml", "--scenario",
                 scenario}),
      tmp + "/policy.log"));
  services.push_back(svr::bench::SpawnLogged(
      in(ws, {bin + "/services/virtual_world/node/svr_virtual_world", "-c", src + "/deploy/config/virtual_world.yaml",
              "--scenario", scenario}),
      tmp + "/virtual_world.log"));
  // Synthesis on the workstation, as deployed; the probe on the robot stands in for an
  // image-driven policy as the AR image's reader there.
  services.push_back(svr::bench::SpawnLogged(
      in(ws, {bin + "/services/synthesis/node/svr_synthesis", "-c", src + "/deploy/config/synthesis.yaml"}),
      tmp + "/synthesis.log"));
  std::cerr << "svr_bench_two_hosts: " << result.name << ", " << seconds << " s of the cut-in (logs in " << tmp
            << ")\n";
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(static_cast<int>(seconds * 3 + 60));
  for (pid_t probe : probes) {
    int status = 0;
    bool exited = false;
    while (!exited && std::chrono::steady_clock::now() < give_up) {
      exited = ::waitpid(probe, &status, WNOHANG) == probe;
      if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!exited) svr::bench::StopChild(probe);  // it writes what it has on SIGTERM
  }
  for (auto it = services.rbegin(); it != services.rend(); ++it) svr::bench::StopChild(*it);
  if (net) result.link_mb = net->WorkstationRxMb();

  const Log robot_log = ReadLog(tmp + "/robot.csv");
  const Log ws_log = ReadLog(tmp + "/ws.csv");
  auto put = [&](const std::string& path, const std::vector<Sample>& at_receiver, const std::vector<Sample>& at_source) {
    result.latencies_ms[path] = OneWayMs(at_receiver);
    result.counts[path] = std::to_string(at_receiver.size()) + " / " + std::to_string(at_source.size());
  };
  // Each path as its receiver's probe saw it; "sent" counts come from the sender's side.
  put(kPaths[0], ws_log[kCamera], robot_log[kCamera]);
  put(kPaths[1], ws_log[kLidar], robot_log[kLidar]);
  put(kPaths[2], ws_log[kTruth], robot_log[kTruth]);
  put(kPaths[3], robot_log[kPose], ws_log[kPose]);
  put(kPaths[4], robot_log[kVirtualCamera], ws_log[kVirtualCamera]);
  put(kPaths[5], robot_log[kAr], ws_log[kAr]);
  put(kPaths[6], robot_log[kCommand], robot_log[kCommand]);
  result.latencies_ms[kPaths[7]] = EndToEndMs(robot_log);
  result.counts[kPaths[7]] = std::to_string(result.latencies_ms[kPaths[7]].size()) + " frames";
  ArLatencyMs(robot_log, result.latencies_ms[kPaths[8]], result.latencies_ms[kPaths[9]]);
  const std::string of_frames = " of " + std::to_string(robot_log[kCamera].size()) + " frames";
  result.counts[kPaths[8]] = std::to_string(result.latencies_ms[kPaths[8]].size()) + of_frames;
  result.counts[kPaths[9]] = std::to_string(result.latencies_ms[kPaths[9]].size()) + of_frames;
  result.synthesis_summary = SynthesisSummary(tmp + "/synthesis.log");
  std::system(("rm -rf " + tmp + "/bag").c_str());  // hundreds of MB; the logs stay
  return result;
}

std::string Render(const std::vector<LayoutResult>& layouts, const std::string& command, double seconds) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "## Two hosts\n\n";
  out << "The closed loop split over two hosts on one machine: network namespaces `robot` (sensor gateway, sim "
         "source: camera 320x240 at 15 Hz, lidar Spinning16 at 20 Hz, IMU 200 Hz, ground truth 100 Hz; expert "
         "policy at 20 Hz) and `workstation` (virtual world with passthrough colocation, rendering virtual lidar "
         "and camera at every real stamp; synthesis, NC + MAAF as in `deploy/config/synthesis.yaml`; recorder "
         "recording every topic but the virtual renders) joined by a "
         "veth pair, every process on `deploy/fastdds/two_hosts.xml` (UDPv4 only). *One host* is the same set "
         "without namespaces on `deploy/fastdds/single_host.xml` (shared memory). "
      << seconds
      << " s of the cut-in at real time each. A probe participant in each namespace logs every sample's writer "
         "source timestamp and its reception timestamp (one machine, one clock): a path's latency is reception - "
         "source at its receiver. *received / sent* counts samples at the receiver's and at the sender's probe "
         "(best effort: a sample the probe missed is not counted).\n\n";
  out << "End to end, **real camera frame -> drive command**: from the gateway writing a camera frame (stamp t) "
         "to the arrival at the robot of the first drive command the policy wrote after the first virtual pose "
         "with stamp >= t reached the robot; it includes the trip to the workstation and back, the virtual "
         "world's tick and the policy's 20 Hz control period. Today's expert drives from that pose.\n\n";
  out << "Through synthesis, **real camera frame -> AR image at the robot**: from the gateway writing a camera "
         "frame to the arrival at the robot of the AR image with its stamp (the AR image carries the real "
         "frame's header): the frame's trip to the workstation, the wait for the virtual world's render of the "
         "same stamp, pairing, registration and compositing, and the AR image's trip back. The robot's probe "
         "is the AR image's reader there, as an image-driven policy would be. *real camera frame -> AR image -> "
         "next drive command* adds the wait for the first drive command the policy wrote after the AR image "
         "arrived, and its way to the gateway: the expert does not read the image, so this is the AR image's "
         "latency plus the 20 Hz control period's phase, a lower bound for an image-driven policy before its "
         "own inference time. *of N frames*: camera frames the robot's probe saw written; frames without an AR "
         "image were not rendered, not paired or superseded while synthesis was busy (its counters are in its "
         "log).\n\n";
  out << "Command: `" << command << "` (as root, from the repository root)";
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof(when), "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  double load = 0;
  std::ifstream("/proc/loadavg") >> load;
  out << " on " << when << ", `nproc` = " << std::thread::hardware_concurrency()
      << ", shared machine (1-minute load average " << load << " at the end).\n\n";
  out << "| path |";
  for (const LayoutResult& layout : layouts) out << " " << layout.name << " p50 / p99 ms | received / sent |";
  out << "\n|---|";
  for (std::size_t i = 0; i < layouts.size(); ++i) out << "---|---|";
  out << "\n";
  for (const std::string& path : kPaths) {
    out << "| " << path << " |";
    for (const LayoutResult& layout : layouts) {
      const auto found = layout.latencies_ms.find(path);
      if (found == layout.latencies_ms.end() || found->second.empty()) {
        out << " – | " << (layout.counts.count(path) ? layout.counts.at(path) : "0") << " |";
      } else {
        out << " " << Percentile(found->second, 0.5) << " / " << Percentile(found->second, 0.99) << " | "
            << layout.counts.at(path) << " |";
      }
    }
    out << "\n";
  }
  out << "\n";
  for (const LayoutResult& layout : layouts) {
    out << "Synthesis (" << layout.name << ", its own summary at exit): "
        << (layout.synthesis_summary.empty() ? "no summary in its log" : layout.synthesis_summary) << ".\n";
  }
  for (const LayoutResult& layout : layouts) {
    if (layout.link_mb >= 0) {
      out << "Link load (" << layout.name << "): the workstation's end of the veth received " << layout.link_mb
          << " MB in the run.\n";
    }
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_two_hosts: the closed loop across two network namespaces, latency per path"};
  double seconds = 15;
  std::string docs;
  std::string probe;
  app.add_option("--seconds", seconds, "simulated seconds per layout")->check(CLI::Range(2.0, 600.0));
  app.add_option("--write-docs", docs, "rewrite the '## Two hosts' section of this markdown file");
  app.add_option("--probe", probe, "(internal) run as the probe, writing this CSV");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  if (!probe.empty()) return Probe(probe, seconds);
  try {
    if (::geteuid() != 0) throw std::runtime_error("needs root (ip netns)");
    if (!docs.empty()) svr::bench::CheckDocsWritable(docs);
    std::mt19937 random(static_cast<unsigned>(::getpid()));
    ::setenv("SVR_DOMAIN_ID", std::to_string(100 + random() % 100).c_str(), 1);
    char self[4096] = {};
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
    if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
    std::vector<LayoutResult> layouts;
    layouts.push_back(RunLayout(false, seconds, self));
    layouts.push_back(RunLayout(true, seconds, self));
    const std::string table = Render(layouts, svr::bench::CommandLine(argc, argv), seconds);
    std::cout << table;
    if (!docs.empty()) svr::bench::WriteDocsSection(docs, table);
  } catch (const std::exception& error) {
    std::cerr << "svr_bench_two_hosts: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
