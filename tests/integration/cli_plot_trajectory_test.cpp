// `svr bag plot-trajectory` as a user runs it: a small bag with a known true path, twin path
// and agent path in, a top-down PNG and the measured twin-to-truth gap out; exit code 2 (with a
// message) for bad requests, 1 when there is nothing to draw.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/sensor_info.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"
#include "svr_msgs/msg/ScenarioStatePubSubTypes.h"
#include "test_process.h"

namespace {

using ::testing::HasSubstr;
namespace topics = svr::dds::topics;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
const std::string kWorlds = std::string(SVR_SOURCE_DIR) + "/deploy/worlds/";
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kMs = 1'000'000;
// The physical stand-in is the twin shifted by this (X_virtual_physical, a pure translation).
const Eigen::Vector3d kPhysicalInVirtual(0.5, -0.2, 0);
constexpr double kTwinOffsetM = 0.05;  // the twin runs this far to the left (+y) of the truth

// What the picture draws them with (BGR), tools/svr/plot_commands.cpp.
const cv::Vec3b kTruthBgr(60, 170, 60);
const cv::Vec3b kTwinBgr(220, 120, 30);
const cv::Vec3b kAgentBgr(40, 40, 210);
constexpr int kLegendBand = 90;  // px above the map: caption + 3 legend lines

struct BagContent {
  bool truth = true;
  bool offset = true;
  bool twin = true;
  std::string world = "mocam_city";
};

class CliPlotTrajectory : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::path(::testing::TempDir()) / ("svr_cli_plot_" + std::to_string(::getpid()));
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  std::string Path(const std::string& name) const { return (root_ / name).string(); }

  /// 2 s of a robot driving +x at 1 m/s from the physical origin: ground truth at 100 Hz, the
  /// twin at 200 Hz kTwinOffsetM to its left (one twin pose with a zero quaternion, which does
  /// not decode), an agent driving -y at x = 3 m, and the scenario state naming @p content.world.
  std::string MakeBag(const std::string& name, const BagContent& content) {
    svr::bag::BagWriterConfig config;
    config.directory = Path(name);
    svr::bag::BagWriter writer(config);
    writer.AddTopic({topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry", "cdr", ""});
    writer.AddTopic({topics::kSimVirtualFromReal, "geometry_msgs/msg/TransformStamped", "cdr", ""});
    writer.AddTopic({topics::kVirtualOdom, "nav_msgs/msg/Odometry", "cdr", ""});
    writer.AddTopic({topics::kVirtualObstacles, "svr_msgs/msg/ObstacleArray", "cdr", ""});
    writer.AddTopic({topics::kScenarioState, "svr_msgs/msg/ScenarioState", "cdr", ""});
    if (content.offset) {
      geometry_msgs::msg::TransformStamped offset;
      offset.header(svr::msgs::MakeHeader(kT0, svr::dds::frames::kVirtualWorld));
      offset.child_frame_id(svr::dds::frames::kPhysicalWorld);
      offset.transform(svr::msgs::ToTransformMsg(Eigen::Isometry3d(Eigen::Translation3d(kPhysicalInVirtual))));
      writer.Write(topics::kSimVirtualFromReal, kT0,
                   svr::dds::EncodeCdr<geometry_msgs::msg::TransformStampedPubSubType>(offset));
    }
    for (int step = 0; step <= 400; ++step) {  // 5 ms steps
      const std::int64_t t = kT0 + step * 5 * kMs;
      const double x = step * 0.005;
      if (content.truth && step % 2 == 0) {
        const Eigen::Isometry3d X_physical_base(Eigen::Translation3d(x, 0, 0));
        writer.Write(topics::kSimGroundTruthOdom, t,
                     svr::dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(svr::msgs::ToOdometryMsg(
                         svr::msgs::MakeHeader(t, svr::dds::frames::kPhysicalWorld), "base_link", X_physical_base,
                         Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero())));
      }
      if (content.twin) {
        const Eigen::Isometry3d X_virtual_base(
            Eigen::Translation3d(kPhysicalInVirtual + Eigen::Vector3d(x, kTwinOffsetM, 0)));
        nav_msgs::msg::Odometry odom = svr::msgs::ToOdometryMsg(svr::msgs::MakeHeader(t, svr::dds::frames::kVirtualWorld),
                                                                "base_link", X_virtual_base, Eigen::Vector3d(1, 0, 0),
                                                                Eigen::Vector3d::Zero());
        if (step == 200) odom.pose().pose().orientation(geometry_msgs::msg::Quaternion());  // all zero: invalid
        writer.Write(topics::kVirtualOdom, t, svr::dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom));
      }
      if (step % 10 == 0) {
        svr_msgs::msg::ObstacleArray obstacles;
        obstacles.header(svr::msgs::MakeHeader(t, svr::dds::frames::kVirtualWorld));
        svr_msgs::msg::Obstacle agent;
        agent.id("cutter");
        agent.pose(svr::msgs::ToPoseMsg(Eigen::Isometry3d(Eigen::Translation3d(3.0, 1.0 - x, 0.1))));
        agent.size().x(0.4);
        agent.size().y(0.2);
        obstacles.obstacles().push_back(agent);
        writer.Write(topics::kVirtualObstacles, t,
                     svr::dds::EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(obstacles));
        svr_msgs::msg::ScenarioState state;
        state.header(obstacles.header());
        state.scenario("cut_in");
        state.world(content.world);
        state.scenario_time(x);
        writer.Write(topics::kScenarioState, t, svr::dds::EncodeCdr<svr_msgs::msg::ScenarioStatePubSubType>(state));
      }
    }
    writer.Close();
    return config.directory;
  }

 private:
  std::filesystem::path root_;
};

/// Pixels of exactly @p bgr in the map (below the legend band).
int CountColour(const cv::Mat& picture, const cv::Vec3b& bgr) {
  int count = 0;
  for (int v = kLegendBand; v < picture.rows; ++v) {
    for (int u = 0; u < picture.cols; ++u) count += picture.at<cv::Vec3b>(v, u) == bgr ? 1 : 0;
  }
  return count;
}

TEST_F(CliPlotTrajectory, DrawsTruthTwinAndAgentAndMeasuresTheTwinsGap) {
  const std::string bag = MakeBag("bag", {});
  const std::string png = Path("plots/trajectory.png");  // the folder is created
  const auto run = svr::testing::RunCommand(kSvr + " bag plot-trajectory " + bag + " --world " + kWorlds +
                                            "mocam_city.yaml --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("wrote " + png));
  // 201 true poses over 2 m, mapped into the virtual world; 400 twin poses (one did not decode).
  EXPECT_THAT(run.output, ::testing::ContainsRegex("robot, ground truth +/svr/sim/ground_truth/odom +201 poses, 2.00 m"));
  EXPECT_THAT(run.output, ::testing::ContainsRegex("twin +/svr/coloc/virtual_odom +400 poses, 2.00 m"));
  EXPECT_THAT(run.output, HasSubstr("1 agents, cutter 2.00 m"));
  EXPECT_THAT(run.output, HasSubstr("/svr/coloc/virtual_odom: 1 message did not decode (skipped)"));
  // Had the truth not been mapped by X_virtual_physical (or mapped the wrong way), the gap would
  // be |(0.5, -0.25)| = 0.56 m or more, not the twin's 5 cm.
  EXPECT_THAT(run.output, HasSubstr("2-D position gap mean 0.050 m, max 0.050 m (400 twin poses"));

  const cv::Mat picture = cv::imread(png);
  ASSERT_FALSE(picture.empty());
  // The map's window: the paths' box (x 0.5 .. 3 m, y -1 .. 1 m) plus the 1 m margin, at
  // 80 px/m = 360 x 320 px, under the legend band (the legend may make the picture wider).
  EXPECT_NEAR(picture.rows, kLegendBand + 4.0 * 80, 2);
  EXPECT_GE(picture.cols, 4.5 * 80 - 2);
  EXPECT_GT(CountColour(picture, kTruthBgr), 2 * 80) << "the true path (2 m long) is missing";
  EXPECT_GT(CountColour(picture, kTwinBgr), 80) << "the twin's path is missing";
  EXPECT_GT(CountColour(picture, kAgentBgr), 80) << "the agent's path and box are missing";
}

TEST_F(CliPlotTrajectory, WithoutTheSimsOffsetTheTruthIsNotDrawnAndTheOutputSaysWhy) {
  BagContent content;
  content.offset = false;
  const std::string bag = MakeBag("bag", content);
  const std::string png = Path("trajectory.png");
  const auto run = svr::testing::RunCommand(kSvr + " bag plot-trajectory " + bag + " --world " + kWorlds +
                                            "mocam_city.yaml --out " + png);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("201 poses, not drawn: no /svr/sim/ground_truth/virtual_from_real to map it"));
  EXPECT_THAT(run.output, ::testing::Not(HasSubstr("position gap")));
  const cv::Mat picture = cv::imread(png);
  ASSERT_FALSE(picture.empty());
  EXPECT_EQ(CountColour(picture, kTruthBgr), 0);
  EXPECT_GT(CountColour(picture, kTwinBgr), 80);
}

TEST_F(CliPlotTrajectory, RefusesBadRequestsWithExitCode2AndHasNothingToDrawWithExitCode1) {
  const std::string bag = MakeBag("bag", {});
  const std::string plot = kSvr + " bag plot-trajectory ";
  const std::string world = " --world " + kWorlds + "mocam_city.yaml";

  const auto missing = svr::testing::RunCommand(plot + Path("no_bag") + world + " --out " + Path("a.png"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("bag '" + Path("no_bag") + "' does not exist"));

  const auto no_world = svr::testing::RunCommand(plot + bag + " --out " + Path("b.png"));
  EXPECT_EQ(no_world.exit_code, 2) << no_world.output;
  EXPECT_THAT(no_world.output, HasSubstr("--world is required"));

  const auto other_world = svr::testing::RunCommand(plot + bag + " --world " + kWorlds + "agx_indoor.yaml --out " +
                                                    Path("c.png"));
  EXPECT_EQ(other_world.exit_code, 2) << other_world.output;
  EXPECT_THAT(other_world.output, HasSubstr("the bag's scenario cut_in ran on the world 'mocam_city', but --world"));
  EXPECT_FALSE(std::filesystem::exists(Path("c.png")));

  const auto jpeg = svr::testing::RunCommand(plot + bag + world + " --out " + Path("d.jpg"));
  EXPECT_EQ(jpeg.exit_code, 2) << jpeg.output;
  EXPECT_THAT(jpeg.output, HasSubstr("must name a .png file"));

  const auto scale = svr::testing::RunCommand(plot + bag + world + " --out " + Path("e.png") + " --pixels-per-metre 0");
  EXPECT_EQ(scale.exit_code, 2) << scale.output;
  EXPECT_THAT(scale.output, HasSubstr("--pixels-per-metre must be in (0, 400]"));

  BagContent agents_only;
  agents_only.truth = false;
  agents_only.twin = false;
  const auto nothing = svr::testing::RunCommand(plot + MakeBag("agents_only", agents_only) + world + " --out " +
                                                Path("f.png"));
  EXPECT_EQ(nothing.exit_code, 1) << nothing.output;
  EXPECT_THAT(nothing.output, HasSubstr("nothing to draw"));
  EXPECT_FALSE(std::filesystem::exists(Path("f.png")));
}

}  // namespace
