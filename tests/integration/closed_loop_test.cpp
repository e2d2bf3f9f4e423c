// The closed loop over DDS: sensor gateway (sim source), virtual world (passthrough
// colocation) and policy in one process, each its own participant on a private domain, on
// sim time. Every shipped scenario in both worlds with the expert; and the cut-in with a
// driver blind to obstacles must collide.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "closed_loop_support.h"
#include "nav_msgs/msg/Odometry.h"
#include "svr/dds/topics.h"
#include "svr/msgs/time.h"

namespace svr::testing {
namespace {

struct Case {
  const char* file;            // under deploy/scenarios
  double min_distance_m;       // the expert must get at least this far (ground truth)
  unsigned min_junctions;      // route junctions it must drive through
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.file; }

/// Distance the robot really drove, from the sim's ground truth (not from the virtual world).
class GroundTruthOdometer {
 public:
  GroundTruthOdometer() {
    dds::NodeOptions options;
    options.name = "ground_truth_odometer";
    options.heartbeat_period = std::chrono::milliseconds(0);
    node_ = std::make_unique<dds::Node>(options);
    subscription_ = node_->CreateSubscription<nav_msgs::msg::Odometry>(
        dds::topics::kSimGroundTruthOdom, dds::TopicQos::Sensor(200),
        [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
          const Eigen::Vector2d p(odom.pose().pose().position().x(), odom.pose().pose().position().y());
          std::lock_guard<std::mutex> lock(mutex_);
          samples_.emplace_back(msgs::ToNanoseconds(odom.header().stamp()), p);
        });
  }
  /// Driven within [from_ns, to_ns] of sim time: the robot drives on between the scenario's
  /// end and the gateway's stop.
  bool Matched() const { return subscription_->MatchedWriters() > 0; }
  double distance_m(std::int64_t from_ns, std::int64_t to_ns) const {
    std::lock_guard<std::mutex> lock(mutex_);
    double distance = 0;
    for (std::size_t i = 1; i < samples_.size(); ++i) {
      if (samples_[i - 1].first >= from_ns && samples_[i].first <= to_ns) {
        distance += (samples_[i].second - samples_[i - 1].second).norm();
      }
    }
    return distance;
  }

 private:
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<dds::Subscription> subscription_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::int64_t, Eigen::Vector2d>> samples_;  // stamp, position
};

class ExpertDrivesScenario : public ::testing::TestWithParam<Case> {};

TEST_P(ExpertDrivesScenario, WithoutCollisionRoadExitOrMissedTurn) {
  const Case& c = GetParam();
  const std::string path = ShippedPath(std::string("deploy/scenarios/") + c.file);
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  ClosedLoopOptions options;
  options.scenario = path;
  UsePrivateDomain();
  GroundTruthOdometer odometer;
  ClosedLoop loop(options);
  ASSERT_TRUE(WaitUntil([&] { return odometer.Matched(); })) << "no ground truth writer";
  const virtual_world::ScenarioSummary summary = loop.Run();
  loop.Stop();
  const double truth_m = odometer.distance_m(summary.start_stamp_ns, summary.end_stamp_ns);
  std::cout << "ground truth distance " << truth_m << " m, twin " << summary.distance_m << " m\n";
  SCOPED_TRACE(summary.ToTable());
  EXPECT_TRUE(summary.finished);
  EXPECT_EQ(summary.collisions, 0U);
  EXPECT_EQ(summary.road_exits, 0U);
  EXPECT_EQ(summary.missed_turns, 0U);
  EXPECT_GE(summary.junctions_passed, c.min_junctions);
  EXPECT_TRUE(summary.passed) << summary.message;
  // Ground truth: the robot in the physical world drove what the twin saw it drive.
  EXPECT_GE(truth_m, c.min_distance_m);
  EXPECT_NEAR(truth_m, summary.distance_m, 0.01 * summary.distance_m + 0.02);
  // Nothing the policy sent was refused by the gateway as invalid. A command that arrives too
  // old is a stall of this shared machine at 4x real time (one in CI: 186 ms), not the
  // policy's fault; it is counted and shown, not failed on.
  const gateway::GatewayRunStats gateway_stats = loop.gateway().Stats();
  EXPECT_EQ(gateway_stats.commands_rejected - gateway_stats.commands_stale, 0U);
  std::cout << "drive commands rejected as stale: " << gateway_stats.commands_stale << "\n";
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  return std::filesystem::path(info.param.file).stem().string();
}

INSTANTIATE_TEST_SUITE_P(ShippedScenarios, ExpertDrivesScenario,
                         ::testing::Values(Case{"cut_in.yaml", 5.0, 0}, Case{"car_following.yaml", 4.0, 0},
                                           Case{"red_light.yaml", 5.0, 0}, Case{"agx_cut_in.yaml", 3.0, 0},
                                           Case{"agx_car_following.yaml", 3.0, 0},
                                           Case{"agx_red_light.yaml", 3.0, 0}, Case{"turns.yaml", 4.0, 2}),
                         CaseName);

class BlindDriverInCutIn : public ::testing::TestWithParam<const char*> {};

TEST_P(BlindDriverInCutIn, CollidesWithTheCutter) {
  ClosedLoopOptions options;
  options.scenario = ShippedPath(std::string("deploy/scenarios/") + GetParam());
  options.driver = "cruise";
  UsePrivateDomain();
  ClosedLoop loop(options);
  const virtual_world::ScenarioSummary summary = loop.Run();
  SCOPED_TRACE(summary.ToTable());
  EXPECT_TRUE(summary.finished);
  EXPECT_GE(summary.collisions, 1U);
  EXPECT_FALSE(summary.passed);
}

INSTANTIATE_TEST_SUITE_P(BothWorlds, BlindDriverInCutIn, ::testing::Values("cut_in.yaml", "agx_cut_in.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::filesystem::path(info.param).stem().string();
                         });

}  // namespace
}  // namespace svr::testing
