// Robot and workstation as two hosts on one machine (issue 8): network namespaces `robot`
// (sensor gateway in sim, policy) and `workstation` (virtual world, recorder) joined by one
// link, every process on the shipped two-host profile deploy/fastdds/two_hosts.xml (UDP only,
// so nothing bypasses the link through /dev/shm). The cut-in scenario runs across the link
// and passes, and the workstation's bag holds the robot's streams; it still passes with 20 ms
// delay and 2 % loss each way; and when the link is cut mid-run the gateway's watchdog stops
// the robot, which drives on once the link is back. Without multicast, the unicast-peers
// profile deploy/fastdds/two_hosts_unicast.xml connects the hosts. In the first, synthesis runs
// on the workstation too and composites the robot's camera frames; the time from a frame's
// arrival there to its AR image is printed, and colocation (LIS) on the workstation places the
// twin from the robot's lidar and IMU, the robot starting at rest. The impaired and cut-link
// cases keep the virtual world's ground-truth passthrough: under 2 % loss no 600 KB lidar cloud
// (a few hundred IP fragments, best effort) crosses the link whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_reader.h"
#include "svr/vehicle/bicycle.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/DriveStatus.h"
#include "robot_observer.h"
#include "test_domain.h"
#include "test_process.h"
#include "two_hosts_test_support.h"

namespace svr::testing {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

#ifndef SVR_WITH_SYNTHESIS
#define SVR_WITH_SYNTHESIS 0  // a build without the synthesis service (SVR_SERVICES)
#endif
constexpr bool kWithSynthesis = SVR_WITH_SYNTHESIS;
#ifndef SVR_WITH_COLOCATION
#define SVR_WITH_COLOCATION 0  // a build without the colocation service
#endif
constexpr bool kWithColocation = SVR_WITH_COLOCATION;

const std::string kBin = SVR_BINARY_DIR;
const std::string kSrc = SVR_SOURCE_DIR;
const std::string kScenario = kSrc + "/deploy/scenarios/cut_in.yaml";

// deploy/config/sensor_gateway.yaml and policy.yaml, and services/policy/node/policy_node.cpp.
constexpr double kCommandTimeoutS = 0.2;  // the gateway's watchdog
constexpr double kMaxPoseAgeS = 0.5;      // the policy stops commanding on an older pose
constexpr double kControlPeriodS = 0.05;  // the policy's 20 Hz


/// Message counts per topic from `svr bag info`.
std::map<std::string, long> BagCounts(const std::string& bag) {
  const CommandResult info = RunCommand(kBin + "/tools/svr/svr bag info " + bag);
  std::map<std::string, long> counts;
  const std::regex row(R"(^\s+(/\S+)\s+\S+\s+(\d+) msgs)");
  std::istringstream lines(info.output);
  for (std::string line; std::getline(lines, line);) {
    std::smatch match;
    if (std::regex_search(line, match, row)) counts[match[1]] = std::stol(match[2]);
  }
  return counts;
}

/// For every AR image in @p bag, its receive time minus that of the real camera frame with the
/// same header stamp (the AR image carries the real frame's header), ms: both received by the
/// recorder, so the link's trip from the robot is not in it.
std::vector<double> CameraToArMs(const std::string& bag) {
  bag::BagReader reader(bag);
  reader.SetTopicFilter({dds::topics::kRealCameraImage, dds::topics::kArCameraImage});
  std::map<std::int64_t, std::int64_t> camera_received;  // stamp -> receive time
  std::vector<std::pair<std::int64_t, std::int64_t>> ar;  // stamp, receive time
  while (const auto message = reader.ReadNext()) {
    sensor_msgs::msg::Image image;
    if (!dds::DecodeCdr<sensor_msgs::msg::ImagePubSubType>(message->serialized, image)) continue;
    const std::int64_t stamp = msgs::ToNanoseconds(image.header().stamp());
    if (message->topic == dds::topics::kRealCameraImage) {
      camera_received.emplace(stamp, message->receive_time_ns);
    } else {
      ar.emplace_back(stamp, message->receive_time_ns);
    }
  }
  std::vector<double> ms;
  for (const auto& [stamp, received] : ar) {
    const auto camera = camera_received.find(stamp);
    if (camera != camera_received.end()) ms.push_back(static_cast<double>(received - camera->second) * 1e-6);
  }
  std::sort(ms.begin(), ms.end());
  return ms;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (IpCommand().empty()) GTEST_SKIP() << "`ip` (iproute2) is not installed";
    std::string why;
    if (!TwoNamespaces::Permitted(&why)) {
      GTEST_SKIP() << "network namespaces are not permitted here (needs root or CAP_SYS_ADMIN and CAP_NET_ADMIN, "
                      "e.g. not in an unprivileged container): `ip netns add` said: "
                   << why;
    }
    RemoveStaleNamespaces();
    UsePrivateDomain();
    // Every process of the test, the observer included, on the shipped two-host profile.
    ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", (kSrc + "/deploy/fastdds/two_hosts.xml").c_str(), 1);
    out_ = ::testing::TempDir() + "/two_hosts_" + std::to_string(::getpid());
    RunCommand("rm -rf " + out_ + " && mkdir -p " + out_);
  }
  void TearDown() override {
    // Processes first (they live in the namespaces), then the observer, then the namespaces.
    recorder_.reset();
    synthesis_.reset();
    colocation_.reset();
    world_.reset();
    policy_.reset();
    gateway_.reset();
    observer_.reset();
    net_.reset();
    RunCommand("rm -rf " + out_);
  }

  /// The gateway and policy on the robot, the virtual world on the workstation. @p bag: record
  /// to it (the robot's streams and the workstation's poses and AR images; the virtual renders
  /// stay on the host). @p synthesis: run it on the workstation. @p colocation: run LIS on the
  /// workstation (the robot starts at rest, the policy waits for a pose) instead of the virtual
  /// world's ground-truth passthrough.
  void StartServices(const std::string& bag, bool exit_when_finished, bool synthesis = false, bool colocation = false) {
    const std::string quiet = "warn";
    if (!bag.empty()) {
      recorder_ = std::make_unique<ChildProcess>(net_->In(
          net_->workstation(), {kBin + "/services/recorder/node/svr_recorder", "--all", "--exclude",
                                "^/svr/virtual/.*", "-o", bag, "--log-level", quiet}));
    }
    std::vector<std::string> gateway = {kBin + "/services/sensor_gateway/node/svr_sensor_gateway", "-c",
                                        kSrc + "/deploy/config/sensor_gateway.yaml", "--scenario", kScenario,
                                        "--log-level", quiet};
    std::vector<std::string> policy = {kBin + "/services/policy/node/svr_policy", "-c", kSrc + "/deploy/config/policy.yaml",
                                       "--scenario", kScenario, "--log-level", quiet};
    std::vector<std::string> world = {kBin + "/services/virtual_world/node/svr_virtual_world", "-c",
                                      kSrc + "/deploy/config/virtual_world.yaml", "--scenario", kScenario,
                                      "--log-level", quiet, "--summary", out_ + "/summary.yaml"};
    if (exit_when_finished) world.push_back("--exit-when-finished");
    if (colocation) {
      // As deploy/run_scenario.sh runs it.
      gateway.push_back("--start-at-rest");
      policy.push_back("--hold-without-pose");
      world.insert(world.end(), {"--ego-pose", "colocation"});
      colocation_ = std::make_unique<ChildProcess>(net_->In(
          net_->workstation(), {kBin + "/services/colocation/node/svr_colocation", "-c",
                                kSrc + "/deploy/config/colocation.yaml", "--scenario", kScenario, "--log-level", quiet}));
    }
    gateway_ = std::make_unique<ChildProcess>(net_->In(net_->robot(), gateway));
    policy_ = std::make_unique<ChildProcess>(net_->In(net_->robot(), policy));
    world_ = std::make_unique<ChildProcess>(net_->In(net_->workstation(), world));
    if (synthesis) {
      synthesis_ = std::make_unique<ChildProcess>(net_->In(
          net_->workstation(), {kBin + "/services/synthesis/node/svr_synthesis", "-c",
                                kSrc + "/deploy/config/synthesis.yaml", "--log-level", quiet}));
    }
  }

  /// Runs the cut-in to its end across the link; the virtual world's exit code (0: passed).
  int RunScenarioToTheEnd(const std::string& bag, bool synthesis = false, bool colocation = false) {
    StartServices(bag, true, synthesis, colocation);
    // 20 s of scenario at real time, start-up and discovery on a loaded machine.
    const int world_exit = world_->Wait(100s);
    if (synthesis_) {
      EXPECT_EQ(synthesis_->StopWith(SIGTERM), 0);
    }
    if (colocation_) {
      EXPECT_EQ(colocation_->StopWith(SIGTERM), 0);
    }
    if (recorder_) {
      EXPECT_EQ(recorder_->StopWith(SIGTERM, 30s), 0) << "the recorder did not close its bag";
    }
    EXPECT_EQ(policy_->StopWith(SIGTERM), 0);
    EXPECT_EQ(gateway_->StopWith(SIGTERM), 0);
    return world_exit;
  }

  std::unique_ptr<TwoNamespaces> net_;
  std::unique_ptr<RobotObserver> observer_;
  std::unique_ptr<ChildProcess> recorder_, gateway_, policy_, world_, synthesis_, colocation_;
  std::string out_;
};

TEST_F(TwoHosts, CutInAcrossTheLinkPassesAndTheWorkstationRecordsTheRobot) {
  net_ = std::make_unique<TwoNamespaces>();
  const std::string bag = out_ + "/bag";
  const int world_exit = RunScenarioToTheEnd(bag, kWithSynthesis, kWithColocation);
  const std::string summary = ReadFile(out_ + "/summary.yaml");
  ASSERT_EQ(world_exit, 0) << "the cut-in did not pass across the link:\n" << summary;
  EXPECT_THAT(summary, HasSubstr("passed: true"));
  EXPECT_THAT(summary, HasSubstr("collisions: 0"));

  // The workstation recorded what only the robot produces, at close to its rates.
  const std::map<std::string, long> counts = BagCounts(bag);
  const double scenario_s = 20.0;  // deploy/scenarios/cut_in.yaml duration_s
  const std::map<std::string, double> robot_rates_hz = {
      {"/svr/real/camera/image", 15}, {"/svr/real/lidar/points", 20}, {"/svr/real/imu", 200},
      {"/svr/drive/cmd", 20},         {"/svr/drive/status", 50},      {"/clock", 100}};
  for (const auto& [topic, rate] : robot_rates_hz) {
    const long count = counts.count(topic) ? counts.at(topic) : 0;
    std::cout << topic << ": " << count << " messages in the workstation's bag (" << rate * scenario_s
              << " produced at the nominal rate)\n";
    // Half the nominal count: best-effort streams on a loaded 2-core machine lose some.
    EXPECT_GE(count, static_cast<long>(0.5 * rate * scenario_s)) << topic << " did not cross the link";
  }
  EXPECT_GT(counts.count("/svr/coloc/virtual_odom") ? counts.at("/svr/coloc/virtual_odom") : 0, 0);
  if (kWithColocation) {
    EXPECT_GT(counts.count("/svr/coloc/status") ? counts.at("/svr/coloc/status") : 0, 0)
        << "colocation on the workstation published no status";
  }

  // Every recorded camera image (320 x 240 RGB) came through the link, not shared memory.
  const std::uint64_t rx = net_->WorkstationRxBytes();
  const std::uint64_t images = counts.count("/svr/real/camera/image") ? counts.at("/svr/real/camera/image") : 0;
  std::cout << "workstation link received " << rx / 1e6 << " MB\n";
  EXPECT_GE(rx, images * 320 * 240 * 3);

  if (!kWithSynthesis) return;
  // Synthesis on the workstation composited the robot's frames. Not every frame: the virtual
  // world renders only when it is free and synthesis skips pairs while busy, so a quarter of
  // the nominal count is the bound on this loaded machine.
  const long ar = counts.count("/svr/ar/camera/image") ? counts.at("/svr/ar/camera/image") : 0;
  std::cout << "/svr/ar/camera/image: " << ar << " AR images in the workstation's bag (" << images
            << " camera frames)\n";
  EXPECT_GE(ar, static_cast<long>(0.25 * 15 * scenario_s)) << "synthesis composited too few of the robot's frames";
  const std::vector<double> to_ar = CameraToArMs(bag);
  ASSERT_FALSE(to_ar.empty()) << "no AR image has the stamp of a recorded camera frame";
  std::cout << "camera frame at the workstation -> its AR image there (recorder's receive times, " << to_ar.size()
            << " frames): median " << to_ar[to_ar.size() / 2] << " ms, p99 "
            << to_ar[std::min(to_ar.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(to_ar.size())))]
            << " ms, max " << to_ar.back() << " ms\n";
  EXPECT_GT(to_ar.front(), 0.0) << "an AR image cannot come before its camera frame";
}

TEST_F(TwoHosts, CutInStillPassesWith20msDelayAnd2PercentLoss) {
  const TwoNamespaces::Impairment impairment{20ms, 0.02};
  const bool netem = TwoNamespaces::KernelHasNetem();
  if (netem) {
    net_ = std::make_unique<TwoNamespaces>();
    net_->AddNetem(impairment);
  } else {
    // This kernel has no netem qdisc (CONFIG_NET_SCH_NETEM): the same impairment in user space.
    net_ = std::make_unique<TwoNamespaces>(&impairment);
  }
  std::cout << "impairment: 20 ms delay, 2 % loss each way, by "
            << (netem ? "tc netem on the veth pair" : "a user-space TAP link (kernel without netem)") << "\n";

  // The impairment is in place: a UDP echo across the link takes two delays.
  auto echo_server = std::make_unique<ChildProcess>(net_->In(
      net_->workstation(),
      {"/usr/bin/python3", "-c",
       "import socket\ns=socket.socket(socket.AF_INET,socket.SOCK_DGRAM)\ns.bind(('10.77.0.2',47000))\n"
       "while True:\n d,a=s.recvfrom(64)\n s.sendto(d,a)"}));
  // Each ping carries its number and only its own echo counts: on a loaded machine an echo can
  // come after its ping timed out, and would otherwise pass for the next ping's (a ~0 ms
  // "round trip"). Pings start once the server answers at all (its start-up is not the link).
  const CommandResult echo = RunCommand(
      "ip netns exec " + net_->robot() +
      " python3 -c \"import socket,time,statistics\ns=socket.socket(socket.AF_INET,socket.SOCK_DGRAM)\n"
      "def ping(i, timeout):\n t=time.monotonic()\n s.sendto(str(i).encode(),('10.77.0.2',47000))\n"
      " while True:\n  left=t+timeout-time.monotonic()\n  if left<=0: return None\n  s.settimeout(left)\n"
      "  try: d,a=s.recvfrom(64)\n  except socket.timeout: return None\n"
      "  if d==str(i).encode(): return time.monotonic()-t\n"
      "up=False\nfor i in range(100):\n if ping(-1-i,0.1) is not None: up=True; break\n"
      "r=[x for x in (ping(i,0.5) for i in range(40)) if x is not None]\n"
      "print('%.1f %d' % (statistics.median(r)*1e3 if r else 0, 40-len(r)) if up else 'server-down')\"");
  echo_server.reset();
  double rtt_ms = 0;
  int lost = -1;
  std::istringstream(echo.output) >> rtt_ms >> lost;
  std::cout << "UDP echo across the link: median round trip " << rtt_ms << " ms, " << lost << " of 40 lost\n";
  EXPECT_GE(rtt_ms, 39.0) << echo.output;  // 2 x 20 ms, less 1 ms of timer slack
  EXPECT_LT(rtt_ms, 100.0) << echo.output;

  const std::string bag = out_ + "/bag";
  const int world_exit = RunScenarioToTheEnd(bag);
  const std::string summary = ReadFile(out_ + "/summary.yaml");
  EXPECT_EQ(world_exit, 0) << "the cut-in did not pass with delay and loss:\n" << summary;
  EXPECT_THAT(summary, HasSubstr("passed: true"));
  // Reliable commands are repaired; a best-effort large sample is lost with any one of its
  // IP fragments (a 230 KB image is ~160 of them: 0.98^160 = 4 % survive). What got through:
  const std::map<std::string, long> counts = BagCounts(bag);
  for (const std::string topic : {"/svr/drive/cmd", "/svr/real/imu", "/svr/real/camera/image", "/svr/real/lidar/points"}) {
    std::cout << topic << ": " << (counts.count(topic) ? counts.at(topic) : 0) << " messages in the workstation's bag\n";
  }
  EXPECT_GE(counts.count("/svr/drive/cmd") ? counts.at("/svr/drive/cmd") : 0, static_cast<long>(0.5 * 20 * 20.0));
  if (net_->tap_link() != nullptr) {
    const double frames = static_cast<double>(net_->tap_link()->forwarded() + net_->tap_link()->dropped());
    const double loss = static_cast<double>(net_->tap_link()->dropped()) / std::max(1.0, frames);
    std::cout << "link: " << frames << " frames, " << 100 * loss << " % dropped\n";
    EXPECT_NEAR(loss, 0.02, 0.01);
  }
}

TEST_F(TwoHosts, CuttingTheLinkStopsTheRobotByWatchdogAndTheLoopRecovers) {
  net_ = std::make_unique<TwoNamespaces>();
  StartServices("", false);
  net_->EnterRobot();
  observer_ = std::make_unique<RobotObserver>();
  ASSERT_TRUE(WaitUntil([&] { return observer_->SimTimeS() > 4.0 && observer_->Speed() > 0.3; }, 90s))
      << "the robot did not start driving across the link";

  // Cut the cable. The robot keeps its own loop (clock, sensors, policy, gateway), but the
  // policy's pose comes from the workstation: it stops commanding once the pose is stale,
  // and the gateway's watchdog brakes.
  net_->SetLink(false);
  const double cut_s = observer_->SimTimeS();
  ASSERT_TRUE(WaitUntil([&] { return observer_->SimTimeS() > cut_s + 3.0; }, 30s));

  const std::optional<std::int64_t> last_command = observer_->last_command_ns();
  ASSERT_TRUE(last_command.has_value());
  const std::vector<RobotObserver::Truth> truth = observer_->truth();
  const RobotObserver::Truth* at_command = nullptr;
  const RobotObserver::Truth* at_rest = nullptr;
  for (const RobotObserver::Truth& sample : truth) {
    if (sample.t_ns <= *last_command) at_command = &sample;
    if (sample.t_ns > *last_command && at_rest == nullptr && sample.speed == 0.0) at_rest = &sample;
  }
  ASSERT_NE(at_command, nullptr);
  ASSERT_NE(at_rest, nullptr) << "the robot never stopped after the link was cut";
  bool watchdog_stop = false;
  for (const RobotObserver::Status& status : observer_->status()) {
    if (status.t_ns > *last_command && status.state == svr_msgs::msg::DriveStatus_Constants::STATE_WATCHDOG_STOP) {
      watchdog_stop = true;
    }
  }
  EXPECT_TRUE(watchdog_stop) << "the gateway never reported a watchdog stop";

  // The last command is at most the pose age limit (plus a control period) after the cut;
  // one ground-truth period (10 ms) of slack for where "the cut" falls in sim time.
  const double last_command_s = static_cast<double>(*last_command) * 1e-9;
  EXPECT_LE(last_command_s - cut_s, kMaxPoseAgeS + kControlPeriodS + 0.01);
  // From the last command: the watchdog timeout (the last command may still accelerate),
  // then full braking; one physics step (5 ms) and one ground-truth period of slack.
  const vehicle::VehicleParams params;
  const double v = at_command->speed;
  const double decel = params.max_brake_decel_m_s2 + params.rolling_resistance_m_s2;
  const double v_trip = std::min(params.max_speed_m_s, v + params.max_accel_m_s2 * kCommandTimeoutS);
  const double max_time_s = kCommandTimeoutS + v_trip / decel + 0.015;
  const double stop_time_s = static_cast<double>(at_rest->t_ns - *last_command) * 1e-9;
  std::cout << "link cut at " << cut_s << " s (sim); last command " << last_command_s - cut_s << " s later at " << v
            << " m/s; at rest " << stop_time_s << " s after it (bound " << max_time_s << " s), "
            << (at_rest->p - at_command->p).norm() << " m\n";
  EXPECT_GT(v, 0.3) << "the robot should have been driving when the link was cut";
  EXPECT_LE(stop_time_s, max_time_s);
  EXPECT_EQ(observer_->Speed(), 0.0) << "the robot must stay stopped while the link is down";

  // The link comes back: the workstation's poses reach the policy again and the robot drives.
  net_->SetLink(true);
  const double restored_s = observer_->SimTimeS();
  EXPECT_TRUE(WaitUntil([&] { return observer_->Speed() > 0.2; }, 60s))
      << "the robot did not drive again after the link returned";
  bool driving_again = false;
  for (const RobotObserver::Status& status : observer_->status()) {
    if (static_cast<double>(status.t_ns) * 1e-9 > restored_s &&
        status.state == svr_msgs::msg::DriveStatus_Constants::STATE_DRIVING) {
      driving_again = true;
    }
  }
  EXPECT_TRUE(driving_again) << "the gateway did not return to driving";
  std::cout << "driving again " << observer_->SimTimeS() - restored_s << " s (sim) after the link returned\n";
  EXPECT_EQ(gateway_->StopWith(SIGTERM), 0);
  EXPECT_EQ(policy_->StopWith(SIGTERM), 0);
  EXPECT_EQ(world_->StopWith(SIGTERM), 0);
}

TEST_F(TwoHosts, WithoutMulticastTheUnicastPeersProfileConnectsTheHosts) {
  // A link that carries no multicast, as many Wi-Fi and VPN networks.
  const TwoNamespaces::Impairment no_multicast{0ms, 0.0, true};
  net_ = std::make_unique<TwoNamespaces>(&no_multicast);
  // The shipped profile, edited as its comment says: the workstation's and the robot's address.
  std::string profile = ReadFile(kSrc + "/deploy/fastdds/two_hosts_unicast.xml");
  for (const auto& [placeholder, address] : {std::pair<std::string, std::string>{"192.168.1.10", "10.77.0.2"},
                                             std::pair<std::string, std::string>{"192.168.1.20", "10.77.0.1"}}) {
    const std::string tag = "<address>" + placeholder + "</address>";
    ASSERT_NE(profile.find(tag), std::string::npos) << "two_hosts_unicast.xml no longer has " << tag;
    profile.replace(profile.find(tag), tag.size(), "<address>" + address + "</address>");
  }
  const std::string peers_profile = out_ + "/two_hosts_unicast.xml";
  std::ofstream(peers_profile) << profile;
  const std::string list = "ip netns exec " + net_->workstation() + " " + kBin + "/tools/svr/svr node list --wait 4";

  // Control: without multicast, multicast discovery (two_hosts.xml on both sides) does not
  // find the other host, so what connects them below is the unicast peers.
  {
    ChildProcess gateway(net_->In(net_->robot(), {kBin + "/services/sensor_gateway/node/svr_sensor_gateway", "-c",
                                                  kSrc + "/deploy/config/sensor_gateway.yaml", "--log-level", "warn"}));
    const CommandResult multicast = RunCommand(list);
    EXPECT_EQ(multicast.output.find("svr_sensor_gateway"), std::string::npos) << multicast.output;
    EXPECT_EQ(gateway.StopWith(SIGTERM), 0);
  }

  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", peers_profile.c_str(), 1);
  const std::string bag = out_ + "/bag";
  StartServices(bag, true);
  CommandResult unicast;
  for (int attempt = 0; attempt < 5 && unicast.output.find("svr_sensor_gateway") == std::string::npos; ++attempt) {
    unicast = RunCommand(list);
  }
  EXPECT_THAT(unicast.output, HasSubstr("svr_sensor_gateway"));

  const int world_exit = world_->Wait(100s);
  EXPECT_EQ(recorder_->StopWith(SIGTERM, 30s), 0);
  EXPECT_EQ(policy_->StopWith(SIGTERM), 0);
  EXPECT_EQ(gateway_->StopWith(SIGTERM), 0);
  const std::string summary = ReadFile(out_ + "/summary.yaml");
  EXPECT_EQ(world_exit, 0) << "the cut-in did not pass over unicast discovery:\n" << summary;
  const std::map<std::string, long> counts = BagCounts(bag);
  std::cout << "unicast peers: " << (counts.count("/svr/real/camera/image") ? counts.at("/svr/real/camera/image") : 0)
            << " camera images, " << (counts.count("/svr/drive/cmd") ? counts.at("/svr/drive/cmd") : 0)
            << " drive commands in the workstation's bag\n";
  EXPECT_GT(counts.count("/svr/real/camera/image") ? counts.at("/svr/real/camera/image") : 0, 150);
  EXPECT_GT(counts.count("/svr/drive/cmd") ? counts.at("/svr/drive/cmd") : 0, 200);
}

}  // namespace
}  // namespace svr::testing
