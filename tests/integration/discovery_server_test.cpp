// SVR endpoints among Fast DDS participants that know none of SVR's types: a plain Fast DDS
// 2.9 application on the same domain, and the `fastdds discovery` server of the shipped
// discovery_client.xml profile. Both used to die of SIGSEGV as soon as an SVR writer was
// announced (they built a dynamic type from its type object); SVR now announces type
// information only. Each test runs in its own process (gtest_discover_tests), so the profile
// set in one test is read fresh and a forked child inherits no registered type.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/dds/domain.h"
#include "svr/dds/node.h"
#include "svr_msgs/msg/ColocationStatus.h"
#include "svr_msgs/msg/SynthesisReport.h"
#include "test_domain.h"
#include "test_process.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace svr::dds {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

constexpr const char* kPlainTopicPrefix = "rt/test/plain/";
constexpr int kPlainTopics = 8;

/// A participant with no types registered: counts the writers it discovers on
/// kPlainTopicPrefix topics. Exits 0 once it has seen all of them and stayed alive 2 s more,
/// 2 if they did not all show up within 30 s.
int RunPlainParticipant() {
  struct Listener : fdds::DomainParticipantListener {
    std::mutex mutex;
    std::set<std::string> topics;
    void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
      const std::string topic = info.info.topicName().to_string();
      std::lock_guard<std::mutex> lock(mutex);
      if (topic.rfind(kPlainTopicPrefix, 0) == 0) topics.insert(topic);
    }
    std::size_t seen() {
      std::lock_guard<std::mutex> lock(mutex);
      return topics.size();
    }
  } listener;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant =
      factory->create_participant(DomainIdFromEnvironment(), fdds::PARTICIPANT_QOS_DEFAULT, &listener);
  if (participant == nullptr) return 10;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (listener.seen() < static_cast<std::size_t>(kPlainTopics) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  const bool all_seen = listener.seen() == static_cast<std::size_t>(kPlainTopics);
  if (all_seen) std::this_thread::sleep_for(2s);
  participant->set_listener(nullptr);
  factory->delete_participant(participant);
  return all_seen ? 0 : 2;
}

TEST(ForeignParticipants, APlainFastDdsParticipantSurvivesDiscoveringSvrWriters) {
  svr::testing::UsePrivateDomain();
  // Forked before this process creates a node, so the child's type factory is empty.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(RunPlainParticipant());

  NodeOptions options;
  options.name = "announcer";
  Node node(options);
  // Types with sequences of structs, strings and nested headers: what crashed it.
  const std::string prefix = "/test/plain/";
  auto imu = node.CreatePublisher<sensor_msgs::msg::Imu>(prefix + "imu", TopicQos::Sensor());
  auto cloud = node.CreatePublisher<sensor_msgs::msg::PointCloud2>(prefix + "points", TopicQos::Sensor());
  auto image = node.CreatePublisher<sensor_msgs::msg::Image>(prefix + "image", TopicQos::Sensor());
  auto info = node.CreatePublisher<sensor_msgs::msg::CameraInfo>(prefix + "camera_info", TopicQos::Sensor());
  auto odom = node.CreatePublisher<nav_msgs::msg::Odometry>(prefix + "odom", TopicQos::Sensor());
  auto tf = node.CreatePublisher<tf2_msgs::msg::TFMessage>(prefix + "tf", TopicQos::Sensor());
  auto status = node.CreatePublisher<svr_msgs::msg::ColocationStatus>(prefix + "status", TopicQos::Sensor());
  auto report = node.CreatePublisher<svr_msgs::msg::SynthesisReport>(prefix + "report", TopicQos::Sensor());

  int status_code = 0;
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  pid_t waited = 0;
  while ((waited = ::waitpid(child, &status_code, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  if (waited == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    FAIL() << "the plain participant neither finished nor died within 40 s";
  }
  ASSERT_FALSE(WIFSIGNALED(status_code)) << "the plain participant died of signal " << WTERMSIG(status_code)
                                         << " on discovering SVR writers";
  EXPECT_EQ(WEXITSTATUS(status_code), 0) << "2: it did not discover all " << kPlainTopics << " writers";
}

/// A UDP port nobody listens on right now (the kernel's pick, released for the server).
int FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return -1;
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0) {
    port = ntohs(address.sin_port);
  }
  ::close(fd);
  return port;
}

void ReplaceAll(std::string& text, const std::string& from, const std::string& to) {
  ASSERT_NE(text.find(from), std::string::npos) << "the shipped profile has no '" << from << "'";
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

TEST(DiscoveryServer, SvrProcessesTalkThroughTheServerWithTheShippedClientProfile) {
  const std::string server_binary = "/usr/bin/fast-discovery-server";
  if (::access(server_binary.c_str(), X_OK) != 0) {
    GTEST_SKIP() << server_binary << " is not installed (Debian package fastdds-tools, deploy/packages.txt)";
  }
  svr::testing::UsePrivateDomain();  // unused by server discovery; keeps stray multicast apart
  const int port = FreeUdpPort();
  ASSERT_GT(port, 0);

  std::ifstream shipped(std::string(SVR_SOURCE_DIR) + "/deploy/fastdds/discovery_client.xml");
  ASSERT_TRUE(shipped);
  std::string xml((std::istreambuf_iterator<char>(shipped)), std::istreambuf_iterator<char>());
  ReplaceAll(xml, "<address>192.168.1.10</address>", "<address>127.0.0.1</address>");
  ReplaceAll(xml, "<port>11811</port>", "<port>" + std::to_string(port) + "</port>");
  const std::string profile = ::testing::TempDir() + "/svr_discovery_client_" + std::to_string(::getpid()) + ".xml";
  std::ofstream(profile) << xml;
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);  // this process and its children

  svr::testing::ChildProcess server({server_binary, "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)});
  svr::testing::ChildProcess sensors({std::string(SVR_BINARY_DIR) + "/tools/demo_sensors/svr_demo_sensors", "-c",
                                      std::string(SVR_SOURCE_DIR) + "/deploy/config/demo_sensors.yaml"});

  NodeOptions options;
  options.name = "server_client";
  Node node(options);
  std::atomic<int> imu_samples{0};
  std::atomic<int> cloud_samples{0};
  std::atomic<std::size_t> cloud_bytes{0};
  auto imu = node.CreateSubscription<sensor_msgs::msg::Imu>(
      "/svr/demo/imu", TopicQos::Sensor(),
      [&](const sensor_msgs::msg::Imu&, const MessageInfo&) { ++imu_samples; });
  auto cloud = node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
      "/svr/demo/lidar/points", TopicQos::Sensor(), [&](const sensor_msgs::msg::PointCloud2& points, const MessageInfo&) {
        cloud_bytes = points.data().size();
        ++cloud_samples;
      });
  int server_status = 0;
  bool server_exited = false;
  const bool received = svr::testing::WaitUntil(
      [&] {
        server_exited = server.HasExited(&server_status);
        return server_exited || (imu_samples >= 100 && cloud_samples >= 5);
      },
      30000ms);
  ASSERT_FALSE(server_exited) << "the discovery server exited"
                              << (WIFSIGNALED(server_status) ? " of signal " + std::to_string(WTERMSIG(server_status))
                                                             : " with " + std::to_string(WEXITSTATUS(server_status)));
  EXPECT_TRUE(received) << "through the server in 30 s: " << imu_samples << " IMU samples (want 100), "
                        << cloud_samples << " clouds (want 5)";
  EXPECT_GT(cloud_bytes.load(), 100000u) << "the clouds are large samples, fragmented over UDP";
  // The node's graph, learned through the server: the sensors' participant is in it.
  bool saw_sensors = false;
  for (const auto& participant : node.Graph().participants) {
    saw_sensors = saw_sensors || participant.name.find("demo_sensors") != std::string::npos;
  }
  EXPECT_TRUE(saw_sensors);
  EXPECT_EQ(sensors.StopWith(SIGTERM), 0);
  std::remove(profile.c_str());
}

}  // namespace
}  // namespace svr::dds
