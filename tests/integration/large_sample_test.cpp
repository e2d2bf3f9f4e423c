// Two processes on one machine: 1 MB PointCloud2 samples at 50 Hz on a reliable topic
// arrive complete and in order (the shared-memory transport is sized for them).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/dds/node.h"
#include "test_domain.h"

namespace svr::dds {
namespace {

using namespace std::chrono_literals;

constexpr int kSamples = 100;                     // 2 s at 50 Hz
constexpr std::size_t kPayloadBytes = 1'000'000;  // 1 MB of point data
constexpr auto kPeriod = 20ms;                    // 50 Hz

NodeOptions Options(const std::string& name) {
  NodeOptions options;
  options.name = name;
  options.heartbeat_period = 0ms;
  return options;
}

/// The publisher side; runs in the forked child and returns its exit code.
/// @p reader_ready: a pipe the parent writes a byte to once its reader has matched this writer
/// (discovery is not symmetric: the writer may match first, and a volatile reader that has not
/// matched yet never gets the samples written before).
int RunPublisher(int reader_ready) {
  Node node(Options("large_publisher"));
  auto publisher = node.CreatePublisher<sensor_msgs::msg::PointCloud2>("/test/large", TopicQos::Sensor().WithReliable());
  if (!svr::testing::WaitUntil([&] { return publisher->MatchedReaders() == 1; }, 10s)) return 10;
  char byte = 0;
  if (::read(reader_ready, &byte, 1) != 1) return 12;
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.height(1);
  cloud.width(static_cast<std::uint32_t>(kPayloadBytes / 16));
  cloud.point_step(16);
  cloud.row_step(static_cast<std::uint32_t>(kPayloadBytes));
  cloud.data().resize(kPayloadBytes);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < kSamples; ++i) {
    cloud.header().stamp().sec(i);
    // A per-sample pattern so a mixed-up or partial sample is noticed.
    cloud.data()[0] = static_cast<std::uint8_t>(i);
    cloud.data()[kPayloadBytes - 1] = static_cast<std::uint8_t>(255 - i);
    if (!publisher->Publish(cloud)) return 11;
    next += kPeriod;
    std::this_thread::sleep_until(next);
  }
  // Stay until the reader has acknowledged everything (it exits first).
  std::this_thread::sleep_for(3s);
  return 0;
}

TEST(LargeSamples, OneMegabyteCloudsAt50HzArriveWithoutLossBetweenProcesses) {
  svr::testing::UsePrivateDomain();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[1]);
    ::_exit(RunPublisher(ready[0]));
  }
  ::close(ready[0]);

  std::atomic<int> received{0};
  std::atomic<int> out_of_order{0};
  std::atomic<int> corrupted{0};
  {
    Node node(Options("large_subscriber"));
    auto subscription = node.CreateSubscription<sensor_msgs::msg::PointCloud2>(
        "/test/large", TopicQos::Sensor().WithReliable(),
        [&](const sensor_msgs::msg::PointCloud2& cloud, const MessageInfo&) {
          const int index = cloud.header().stamp().sec();
          if (index != received.load()) ++out_of_order;
          if (cloud.data().size() != kPayloadBytes || cloud.data()[0] != static_cast<std::uint8_t>(index) ||
              cloud.data()[kPayloadBytes - 1] != static_cast<std::uint8_t>(255 - index)) {
            ++corrupted;
          }
          ++received;
        });
    EXPECT_TRUE(svr::testing::WaitUntil([&] { return subscription->MatchedWriters() >= 1; }, 10s));
    const char byte = 1;
    ::signal(SIGPIPE, SIG_IGN);  // a publisher that already gave up must fail the test, not kill it
    EXPECT_EQ(::write(ready[1], &byte, 1), 1);
    ::close(ready[1]);
    svr::testing::WaitUntil([&] { return received.load() == kSamples; }, 30s);
    EXPECT_EQ(subscription->lost(), 0U);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "publisher failed (10: no match, 11: write failed, 12: no ready signal)";
  EXPECT_EQ(received.load(), kSamples);
  EXPECT_EQ(out_of_order.load(), 0);
  EXPECT_EQ(corrupted.load(), 0);
}

}  // namespace
}  // namespace svr::dds
