// The virtual sensors' render requests (newest pending per sensor, superseded ones counted)
// and the held-clock detector of the node's run loop.

#include "svr/virtual_world/render_requests.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>

namespace svr::virtual_world {
namespace {

using Sensor = RenderRequests::Sensor;

TEST(RenderRequests, KeepsTheNewestPendingStampPerSensorAndCountsTheRest) {
  RenderRequests requests;
  requests.Request(Sensor::kLidar, 100);
  requests.Request(Sensor::kLidar, 200);  // supersedes 100
  requests.Request(Sensor::kCamera, 150);
  const std::optional<RenderRequests::Batch> batch = requests.Wait();
  ASSERT_TRUE(batch.has_value());
  EXPECT_EQ(batch->lidar_ns, 200);
  EXPECT_EQ(batch->camera_ns, 150);
  EXPECT_EQ(requests.superseded(), 1U);
  // Taken: the next request starts a new batch without counting anything.
  requests.Request(Sensor::kCamera, 300);
  const std::optional<RenderRequests::Batch> next = requests.Wait();
  ASSERT_TRUE(next.has_value());
  EXPECT_FALSE(next->lidar_ns.has_value());
  EXPECT_EQ(next->camera_ns, 300);
  EXPECT_EQ(requests.superseded(), 1U);
}

TEST(RenderRequests, WaitBlocksUntilARequestAndStopEndsIt) {
  RenderRequests requests;
  std::future<std::optional<RenderRequests::Batch>> waiting =
      std::async(std::launch::async, [&] { return requests.Wait(); });
  EXPECT_EQ(waiting.wait_for(std::chrono::milliseconds(50)), std::future_status::timeout);
  requests.Request(Sensor::kLidar, 7);
  ASSERT_EQ(waiting.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_EQ(waiting.get()->lidar_ns, 7);

  std::future<std::optional<RenderRequests::Batch>> stopped =
      std::async(std::launch::async, [&] { return requests.Wait(); });
  requests.Stop();
  ASSERT_EQ(stopped.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_FALSE(stopped.get().has_value());
  requests.Request(Sensor::kCamera, 9);  // after Stop: dropped, Wait stays over
  EXPECT_FALSE(requests.Wait().has_value());
}

TEST(HeldClockDetector, SaysHeldOncePerPeriodWithoutTicks) {
  constexpr std::int64_t kAfterNs = 100;
  HeldClockDetector detector(kAfterNs);
  EXPECT_FALSE(detector.Held(5, 0));     // first look
  EXPECT_FALSE(detector.Held(5, 100));   // not longer than 100 ns yet
  EXPECT_TRUE(detector.Held(5, 101));    // held
  EXPECT_FALSE(detector.Held(5, 150));   // counted again from the report
  EXPECT_TRUE(detector.Held(5, 202));
  EXPECT_FALSE(detector.Held(6, 1000));  // a tick: running again
  EXPECT_FALSE(detector.Held(7, 2000));
  EXPECT_TRUE(detector.Held(7, 2101));
}

}  // namespace
}  // namespace svr::virtual_world
