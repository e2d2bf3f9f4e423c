// `svr bag synthesis-deviation` as the main job runs it: a small bag of a simulated run with
// one virtual agent 1.5 m ahead of a standing robot, a twin pose with a known error and
// synthesis reports with known transforms in; the object deviation (OD) table out. Exit code 1
// (with a message) for a bag without ground truth, 2 for bad arguments.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <regex>

#include <opencv2/core.hpp>

#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/dds/topics.h"
#include "svr/msgs/geometry.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"
#include "svr_msgs/msg/SynthesisReportPubSubTypes.h"
#include "test_process.h"

namespace {

using ::testing::HasSubstr;
namespace topics = svr::dds::topics;
namespace frames = svr::dds::frames;
namespace C = svr_msgs::msg::SynthesisReport_Constants;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint16_t kAgentInstance = 7;
const Eigen::Vector3d kPhysicalInVirtual(0.5, -0.2, 0);
// The robot's camera (svr::sim::RobotCamera): 320 x 240, 70 degree horizontal field of view.
const double kFocal = 160.0 / std::tan(35.0 * M_PI / 180.0);

// The recorded camera: 320 x 240, kFocal, no distortion.
svr::geometry::CameraIntrinsics TestCamera() {
  svr::geometry::CameraIntrinsics camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = camera.fy = kFocal;
  camera.cx = 159.5;
  camera.cy = 119.5;
  return camera;
}

struct BagContent {
  double twin_error_left_m = 0;   ///< the twin (and so the virtual camera) this far to the left
  double h_shift_u_px = 0;        ///< the reports' H: p_real = p_virtual + (this, 0)
  bool ground_truth = true;
  int agent_pixels = 400;         ///< of the agent's instance in the virtual image
  int overscan_px = 0;            ///< of the virtual image: the reports' H includes -(this, this)
  /// The depth warp: the agent's own H shifts p_virtual by (this, 0) (plus the overscan).
  std::optional<double> agent_warp_shift_u_px;
};

BagContent TwinLeftBy(double metres, double h_shift_u_px = 0) {
  BagContent content;
  content.twin_error_left_m = metres;
  content.h_shift_u_px = h_shift_u_px;
  return content;
}

BagContent AgentPixels(int pixels) {
  BagContent content;
  content.agent_pixels = pixels;
  return content;
}

BagContent WithoutGroundTruth() {
  BagContent content;
  content.ground_truth = false;
  return content;
}

class CliSynthesisDeviation : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::path(::testing::TempDir()) / ("svr_cli_deviation_" + std::to_string(::getpid()));
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  /// 1 s at rest at the physical origin: ground truth at 100 Hz; virtual frames at 10 Hz 2 ms
  /// after each real frame, each with its render pose, instance image and obstacles; one
  /// synthesis report per real frame, alternately estimated and fallback.
  std::string MakeBag(const std::string& name, const BagContent& content) {
    svr::bag::BagWriterConfig config;
    config.directory = (root_ / name).string();
    svr::bag::BagWriter writer(config);
    writer.AddTopic({topics::kSimGroundTruthOdom, "nav_msgs/msg/Odometry", "cdr", ""});
    writer.AddTopic({topics::kSimVirtualFromReal, "geometry_msgs/msg/TransformStamped", "cdr", ""});
    writer.AddTopic({topics::kVirtualCameraPose, "geometry_msgs/msg/PoseStamped", "cdr", ""});
    writer.AddTopic({topics::kVirtualCameraInstances, "sensor_msgs/msg/Image", "cdr", ""});
    writer.AddTopic({topics::kVirtualObstacles, "svr_msgs/msg/ObstacleArray", "cdr", ""});
    writer.AddTopic({topics::kSynthesisReport, "svr_msgs/msg/SynthesisReport", "cdr", ""});
    writer.AddTopic({topics::kRealCameraInfo, "sensor_msgs/msg/CameraInfo", "cdr", ""});
    const Eigen::Isometry3d X_virtual_physical{Eigen::Translation3d(kPhysicalInVirtual)};
    writer.Write(topics::kRealCameraInfo, kT0,
                 svr::dds::EncodeCdr<sensor_msgs::msg::CameraInfoPubSubType>(svr::msgs::ToCameraInfoMsg(
                     TestCamera(), svr::msgs::MakeHeader(kT0, frames::kCamera))));
    if (content.ground_truth) {
      geometry_msgs::msg::TransformStamped offset;
      offset.header(svr::msgs::MakeHeader(kT0, frames::kVirtualWorld));
      offset.child_frame_id(frames::kPhysicalWorld);
      offset.transform(svr::msgs::ToTransformMsg(X_virtual_physical));
      writer.Write(topics::kSimVirtualFromReal, kT0,
                   svr::dds::EncodeCdr<geometry_msgs::msg::TransformStampedPubSubType>(offset));
    }
    const Eigen::Isometry3d X_virtual_twin =
        X_virtual_physical * Eigen::Isometry3d(Eigen::Translation3d(0, content.twin_error_left_m, 0));
    cv::Mat instances(240, 320, CV_16UC1, cv::Scalar(0));
    for (int i = 0; i < content.agent_pixels; ++i) instances.at<std::uint16_t>(i / 320, i % 320) = kAgentInstance;
    for (int step = 0; step <= 100; ++step) {  // 10 ms steps
      const std::int64_t t = kT0 + step * 10 * kMs;
      if (content.ground_truth) {
        writer.Write(topics::kSimGroundTruthOdom, t,
                     svr::dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(svr::msgs::ToOdometryMsg(
                         svr::msgs::MakeHeader(t, frames::kPhysicalWorld), "base_link", Eigen::Isometry3d::Identity(),
                         Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())));
      }
      if (step % 10 != 5) continue;
      const std::int64_t t_virtual = t + 2 * kMs;
      geometry_msgs::msg::PoseStamped render_pose;
      render_pose.header(svr::msgs::MakeHeader(t_virtual, frames::kVirtualWorld));
      render_pose.pose(svr::msgs::ToPoseMsg(X_virtual_twin));
      writer.Write(topics::kVirtualCameraPose, t_virtual,
                   svr::dds::EncodeCdr<geometry_msgs::msg::PoseStampedPubSubType>(render_pose));
      writer.Write(topics::kVirtualCameraInstances, t_virtual,
                   svr::dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(
                       svr::msgs::ToImageMsg(instances, "16UC1", svr::msgs::MakeHeader(t_virtual, frames::kCamera))));
      svr_msgs::msg::ObstacleArray obstacles;
      obstacles.header(svr::msgs::MakeHeader(t_virtual, frames::kVirtualWorld));
      svr_msgs::msg::Obstacle agent;
      agent.id("cutter");
      agent.instance(kAgentInstance);
      agent.pose(svr::msgs::ToPoseMsg(X_virtual_physical * Eigen::Isometry3d(Eigen::Translation3d(1.5, 0, 0.1))));
      agent.size().x(0.4);
      agent.size().y(0.2);
      agent.size().z(0.2);
      obstacles.obstacles().push_back(agent);
      writer.Write(topics::kVirtualObstacles, t_virtual,
                   svr::dds::EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(obstacles));
      svr_msgs::msg::SynthesisReport report;
      report.header(svr::msgs::MakeHeader(t, frames::kCamera));
      report.virtual_stamp_offset_ms(2.0);
      report.matcher("nc");
      const double m = content.overscan_px;
      report.H_real_virtual({1, 0, content.h_shift_u_px - m, 0, 1, -m, 0, 0, 1});
      report.overscan_px(static_cast<std::uint16_t>(content.overscan_px));
      if (content.agent_warp_shift_u_px) {
        svr_msgs::msg::ObjectWarp warp;
        warp.instance(kAgentInstance);
        warp.H_real_virtual({1, 0, *content.agent_warp_shift_u_px - m, 0, 1, -m, 0, 0, 1});
        report.object_warps().push_back(warp);
        report.depth_warp_applied(true);
      }
      report.transform_source(step % 20 == 5 ? C::SOURCE_ESTIMATED : C::SOURCE_PREVIOUS_TRANSFORM);
      report.rejection(step % 20 == 5 ? "accepted" : "too_few_inliers");
      report.matches_before_filter(40);
      report.matches_on_objects(6);
      report.matches_after_filter(30);
      writer.Write(topics::kSynthesisReport, t + 40 * kMs,
                   svr::dds::EncodeCdr<svr_msgs::msg::SynthesisReportPubSubType>(report));
    }
    writer.Close();
    return config.directory;
  }

 private:
  std::filesystem::path root_;
};

/// The value of table row @p key as a number (the first one in its value cell), NaN if absent.
double Row(const std::string& table, const std::string& key) {
  std::smatch match;
  const std::regex row("\\| " + std::regex_replace(key, std::regex(R"([()=>%/.])"), R"(\$&)") +
                       R"( \| ([-0-9.]+))");
  return std::regex_search(table, match, row) ? std::stod(match[1]) : std::nan("");
}

TEST_F(CliSynthesisDeviation, AnExactTwinWithoutRegistrationDeviatesNothing) {
  const auto result = svr::testing::RunCommand(kSvr + " bag synthesis-deviation " + MakeBag("exact", {}));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("| AR frames reported | 10 |"));
  EXPECT_THAT(result.output, HasSubstr("| objects evaluated (>= 50 px in the virtual image) | 10 in 10 frames |"));
  EXPECT_NEAR(Row(result.output, "mean OD"), 0.0, 1e-9) << result.output;
  EXPECT_THAT(result.output, HasSubstr("| OD < 5 % / OD > 10 % | 100.00 % / 0.00 % |"));
  EXPECT_THAT(result.output, HasSubstr("| mean OD, the frame's own estimate (objects) | 0.00 % (5) |"));
  EXPECT_THAT(result.output, HasSubstr("| mean OD, a fallback transform (objects) | 0.00 % (5) |"));
  EXPECT_THAT(result.output,
              HasSubstr("| median matches: the matcher's / on the objects (dropped) / for the fit | 40 / 6 / 30 |"));
  EXPECT_THAT(result.output, HasSubstr("| frames whose own estimate was rejected, by reason | too_few_inliers 5 |"));
}

TEST_F(CliSynthesisDeviation, AColocationErrorDeviatesAndAGoodTransformTakesItBack) {
  // The twin 5 cm to the left: the virtual camera sees the agent further right, by about
  // f * 0.05 / depth px (depth ~1.38 m along the optical axis): ~8 px.
  const double shift_px = kFocal * 0.05 / 1.38;
  const auto unregistered = svr::testing::RunCommand(
      kSvr + " bag synthesis-deviation " + MakeBag("left", TwinLeftBy(0.05)));
  const auto registered = svr::testing::RunCommand(
      kSvr + " bag synthesis-deviation " +
      MakeBag("left_registered", TwinLeftBy(0.05, -shift_px)));
  ASSERT_EQ(unregistered.exit_code, 0) << unregistered.output;
  ASSERT_EQ(registered.exit_code, 0) << registered.output;
  const double od_identity = Row(unregistered.output, "mean OD");
  // An 8 px sideways shift against labelled points some 100 px away, mostly sideways of the
  // agent too: |d1 - d2| is most of the shift, OD several per cent (7.05 % measured).
  EXPECT_GT(od_identity, 4.0) << unregistered.output;
  EXPECT_LT(od_identity, 10.0) << unregistered.output;
  EXPECT_NEAR(Row(unregistered.output, "mean OD of the same objects without registration (H = I)"), od_identity, 1e-9);
  // The shift puts the corners back to within the perspective's residual.
  EXPECT_LT(Row(registered.output, "mean OD"), od_identity / 4) << registered.output;
  EXPECT_NEAR(Row(registered.output, "mean OD of the same objects without registration (H = I)"), od_identity, 1e-9);
}

TEST_F(CliSynthesisDeviation, TheOverscanAndAnObjectsOwnWarpAreAccountedFor) {
  // An exact twin rendered with a 32 px margin: H only removes the margin.
  BagContent exact;
  exact.overscan_px = 32;
  const auto overscan = svr::testing::RunCommand(kSvr + " bag synthesis-deviation " + MakeBag("overscan", exact));
  ASSERT_EQ(overscan.exit_code, 0) << overscan.output;
  EXPECT_NEAR(Row(overscan.output, "mean OD"), 0.0, 1e-9) << overscan.output;
  // The twin 5 cm to the left, the image's H does not register, the agent's own warp does.
  const double shift_px = kFocal * 0.05 / 1.38;
  BagContent warped = TwinLeftBy(0.05);
  warped.overscan_px = 32;
  warped.agent_warp_shift_u_px = -shift_px;
  const auto result = svr::testing::RunCommand(kSvr + " bag synthesis-deviation " + MakeBag("warped", warped));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const double od_identity = Row(result.output, "mean OD of the same objects without registration (H = I)");
  EXPECT_GT(od_identity, 4.0) << result.output;
  EXPECT_LT(Row(result.output, "mean OD"), od_identity / 4) << result.output;
}

TEST_F(CliSynthesisDeviation, AnAgentBarelyInViewIsNotEvaluated) {
  const auto result =
      svr::testing::RunCommand(kSvr + " bag synthesis-deviation " + MakeBag("tiny", AgentPixels(10)));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("| objects evaluated (>= 50 px in the virtual image) | 0 in 0 frames |"));
  EXPECT_THAT(result.output, HasSubstr("| 10 / 0 / 0 / 0 / 0 |"));
  const auto lowered = svr::testing::RunCommand(kSvr + " bag synthesis-deviation --min-object-pixels 5 " +
                                                MakeBag("tiny_counted", AgentPixels(10)));
  EXPECT_THAT(lowered.output, HasSubstr("| objects evaluated (>= 5 px in the virtual image) | 10 in 10 frames |"));
}

TEST_F(CliSynthesisDeviation, ARunWithoutGroundTruthOrABadRequestIsRefusedClearly) {
  const auto real_robot =
      svr::testing::RunCommand(kSvr + " bag synthesis-deviation " + MakeBag("real", WithoutGroundTruth()));
  EXPECT_EQ(real_robot.exit_code, 1);
  EXPECT_THAT(real_robot.output, HasSubstr("no ground truth"));
  const auto missing = svr::testing::RunCommand(kSvr + " bag synthesis-deviation /nonexistent/bag");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("no bag at /nonexistent/bag"));
  const auto bad_option = svr::testing::RunCommand(kSvr + " bag synthesis-deviation --min-object-pixels 0 " +
                                                   MakeBag("exact", {}));
  EXPECT_EQ(bad_option.exit_code, 2);
  EXPECT_THAT(bad_option.output, HasSubstr("--min-object-pixels must be >= 1"));
}

}  // namespace
