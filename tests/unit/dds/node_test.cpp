// svr::dds::Node on its own (one participant, no peers): options, counters, the clock. Topics
// between participants are the integration tests' (integration_node_pubsub_test).

#include "svr/dds/node.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "test_domain.h"

namespace svr::dds {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

class NodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { domain_ = svr::testing::UsePrivateDomain(); }
  static NodeOptions Options(const std::string& name) {
    NodeOptions options;
    options.name = name;
    options.domain_id = domain_;
    options.heartbeat_period = std::chrono::milliseconds(0);
    return options;
  }
  static int domain_;
};
int NodeTest::domain_ = 0;

TEST_F(NodeTest, KeepsItsNameAndDomain) {
  Node node(Options("svr_node_test"));
  EXPECT_EQ(node.name(), "svr_node_test");
  EXPECT_EQ(node.domain_id(), domain_);
}

TEST_F(NodeTest, AnEmptyNameIsRefused) {
  EXPECT_THAT([] { Node node(Options("")); }, ThrowsMessage<std::invalid_argument>(HasSubstr("name")));
}

TEST_F(NodeTest, ACounterIsCreatedOnceAndKeepsItsCount) {
  Node node(Options("svr_node_counter_test"));
  Counter& a = node.GetCounter("/svr/real/imu dropped_invalid");
  a.fetch_add(3);
  Counter& again = node.GetCounter("/svr/real/imu dropped_invalid");
  EXPECT_EQ(&a, &again);
  EXPECT_EQ(again.load(), 3U);
  EXPECT_EQ(node.GetCounter("another").load(), 0U);
}

TEST_F(NodeTest, ASampleFromTheFutureIsCountedAndRejected) {
  Node node(Options("svr_node_future_test"));
  const std::int64_t now = node.Now();
  EXPECT_FALSE(node.RejectFromTheFuture("imu", now));
  EXPECT_FALSE(node.RejectFromTheFuture("imu", now - 3'600'000'000'000));
  EXPECT_TRUE(node.RejectFromTheFuture("imu", std::int64_t{2147483647} * 1'000'000'000));
  EXPECT_TRUE(node.RejectFromTheFuture("imu", now + 60'000'000'000));
  EXPECT_EQ(node.GetCounter("imu from the future").load(), 2U);
}

TEST_F(NodeTest, WithoutSimTimeNowIsTheSystemClock) {
  Node node(Options("svr_node_clock_test"));
  const auto system_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  const std::int64_t before = system_ns();
  const std::int64_t now = node.Now();
  const std::int64_t after = system_ns();
  EXPECT_GE(now, before);
  EXPECT_LE(now, after);
}

TEST_F(NodeTest, SleepUntilReturnsAtOnceForThePastAndGivesUpAfterTheWallWait) {
  Node node(Options("svr_node_sleep_test"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(node.SleepUntil(node.Now() - 1'000'000'000, std::chrono::milliseconds(500)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(400));
  // An hour ahead with a 20 ms wall wait: false, after about 20 ms (no upper bound on a
  // loaded machine beyond the test's timeout).
  const auto wait_start = std::chrono::steady_clock::now();
  EXPECT_FALSE(node.SleepUntil(node.Now() + 3'600'000'000'000LL, std::chrono::milliseconds(20)));
  EXPECT_GE(std::chrono::steady_clock::now() - wait_start, std::chrono::milliseconds(20));
}

TEST_F(NodeTest, WithSimTimeNowIsZeroBeforeTheFirstClock) {
  NodeOptions options = Options("svr_node_sim_time_test");
  options.use_sim_time = true;
  Node node(options);
  EXPECT_EQ(node.Now(), 0);
  EXPECT_FALSE(node.SleepUntil(1, std::chrono::milliseconds(10)));
}

}  // namespace
}  // namespace svr::dds
