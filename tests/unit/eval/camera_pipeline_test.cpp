// The camera stage of the loop harness (svr::eval::CameraPipeline): frames at the camera rate
// with their sizes and encodings, the loop's agents in the twin's render, the AR image of "no
// registration" against NC + MAAF, the labels, determinism, and its config checks. Short
// drives (about a second) keep it fast.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/eval/camera_pipeline.h"
#include "svr/eval/closed_loop.h"
#include "svr/policy/policy_node_config.h"
#include "svr/virtual_world/virtual_world_config.h"

namespace svr::eval {
namespace {

using ::testing::HasSubstr;

constexpr std::int64_t kStartNs = 1'000'000'000;

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }
std::string ShippedWorld(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/worlds/" + name; }

// The physical world with ground truth and the camera only (15 Hz, 320 x 240), the robot
// starting at the scenario's speed, the physical world the twin moved by its calibration
// offset only (so the real background is the twin's and only the agents tell them apart).
LoopConfig CameraLoop(const std::string& scenario_path, double duration_s) {
  LoopConfig config;
  config.scenario_path = scenario_path;
  config.as_built = false;
  config.sim = LoopConfig::TruthOnly();
  config.sim.start_ns = kStartNs;
  config.sim.camera.enabled = true;
  config.start_at_rest = false;
  config.duration_s = duration_s;
  return config;
}

synthesis::SynthesisConfig NoRegistration() {
  synthesis::SynthesisConfig config;
  config.matcher.kind = synthesis::MatcherKind::kNone;
  config.use_motion_filter = false;
  return config;
}

synthesis::SynthesisConfig Svr() {
  synthesis::SynthesisConfig config;
  config.matcher.kind = synthesis::MatcherKind::kNc;
  config.use_motion_filter = true;
  return config;
}

std::vector<CameraSample> Drive(const LoopConfig& loop_config, const CameraPipelineConfig& config) {
  ClosedLoop loop(loop_config);
  std::vector<CameraSample> samples;
  CameraPipeline pipeline(loop, config, [&](const CameraSample& s) { samples.push_back(s); });
  while (loop.Step(&pipeline)) {
  }
  return samples;
}

// A scenario file of its own folder on mocam_city (absolute world path): a parked car
// `gap_m` ahead of the ego's rear axle in its lane.
std::string WriteParkedCarScenario(const std::string& name, double gap_m, bool physical = false) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("svr_camera_pipeline_" + name);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "parked_car.yaml";
  std::ofstream out(path);
  out << "name: parked_car\n"
      << "world: " << ShippedWorld("mocam_city.yaml") << "\n"
      << "physical: " << ShippedWorld("mocam_city.physical.yaml") << "\n"
      << "duration_s: 5\n"
      << "ego:\n  start: {road: main_ew, lane: 0, s_m: 1.4}\n  speed_mps: 0\n"
      << "agents:\n  - id: parked\n    kind: vehicle\n"
      << "    start: {road: main_ew, lane: 0, s_m: " << 1.4 + gap_m << "}\n    speed_mps: 0\n"
      << "    physical: " << (physical ? "true" : "false") << "\n";
  return path.string();
}

// Pixel of @p p_virtual in the twin's image, nullopt if behind the camera or outside.
std::optional<cv::Point> PixelInTwin(const TwinView& view, const sim::CameraConfig& camera,
                                     const Eigen::Vector3d& p_virtual) {
  const Eigen::Vector3d p_camera = view.X_virtual_camera.inverse() * p_virtual;
  if (p_camera.z() <= 0) return std::nullopt;
  const Eigen::Vector2d px = camera.PixelOf(p_camera);
  const cv::Point pixel(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
  if (pixel.x < 0 || pixel.y < 0 || pixel.x >= camera.width || pixel.y >= camera.height) return std::nullopt;
  return pixel;
}

// 255 where any channel of @p a and @p b differs.
cv::Mat Differs(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  std::vector<cv::Mat> channels;
  cv::split(difference, channels);
  cv::Mat any = channels[0].clone();
  for (const cv::Mat& channel : channels) any |= channel;
  return any != 0;
}

// 255 where @p instances shows one of @p ids.
cv::Mat AgentMask(const cv::Mat& instances, const std::vector<std::uint16_t>& ids) {
  cv::Mat mask = cv::Mat::zeros(instances.size(), CV_8UC1);
  for (const std::uint16_t id : ids) mask |= instances == id;
  return mask;
}

double IoU(const cv::Mat& a, const cv::Mat& b) {
  const int either = cv::countNonZero(a | b);
  return either == 0 ? 0.0 : static_cast<double>(cv::countNonZero(a & b)) / either;
}

TEST(CameraPipeline, YieldsAFramePerCameraPeriodWithTheSizesAndEncodingsOfEachImage) {
  LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 1.0);
  CameraPipelineConfig config;
  config.synthesis = NoRegistration();
  const std::vector<CameraSample> samples = Drive(loop_config, config);

  // 15 Hz over [0, 1) s: frames 0..14, stamped start + round(k / 15 s).
  ASSERT_EQ(samples.size(), 15u);
  const int m = config.virtual_overscan_px;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const CameraSample& s = samples[k];
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(s.frame_index, k);
    EXPECT_EQ(s.stamp_ns, kStartNs + std::llround(static_cast<double>(k) * 1e9 / 15));
    EXPECT_EQ(s.real.rgb.type(), CV_8UC3);
    EXPECT_EQ(s.real.rgb.size(), cv::Size(320, 240));
    EXPECT_EQ(s.real.depth.type(), CV_32FC1);
    EXPECT_EQ(s.real.instances.type(), CV_16UC1);
    ASSERT_TRUE(s.twin.has_value());
    EXPECT_EQ(s.twin->overscan_px, m);
    EXPECT_EQ(s.twin->frame.rgb.type(), CV_8UC3);
    EXPECT_EQ(s.twin->frame.rgb.size(), cv::Size(320 + 2 * m, 240 + 2 * m));
    EXPECT_EQ(s.twin->frame.depth.type(), CV_32FC1);
    EXPECT_EQ(s.twin->frame.depth.size(), s.twin->frame.rgb.size());
    EXPECT_EQ(s.twin->frame.instances.type(), CV_16UC1);
    EXPECT_EQ(s.twin->frame.instances.size(), s.twin->frame.rgb.size());
    ASSERT_TRUE(s.ar.has_value());
    EXPECT_EQ(s.ar->ar_rgb.type(), CV_8UC3);
    EXPECT_EQ(s.ar->ar_rgb.size(), cv::Size(320, 240));
    EXPECT_EQ(s.ar->object_mask.type(), CV_8UC1);
    // The labels: the latest ground truth (100 Hz) is at most one of its periods old.
    EXPECT_LE(s.ego_stamp_ns, s.stamp_ns);
    EXPECT_LT(s.stamp_ns - s.ego_stamp_ns, 10'000'000);
  }
}

TEST(CameraPipeline, WithoutTheAStageOrAPoseItGivesNoArOrTwinView) {
  LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 0.2);
  ClosedLoop loop(loop_config);
  std::vector<CameraSample> samples;
  CameraPipeline pipeline(loop, {}, [&](const CameraSample& s) { samples.push_back(s); });
  pipeline.SetPoseSource([](Nanoseconds, const Eigen::Isometry3d&) { return std::nullopt; });
  while (loop.Step(&pipeline)) {
  }
  ASSERT_EQ(samples.size(), 3u);  // 0, 1/15 and 2/15 s
  for (const CameraSample& s : samples) {
    EXPECT_FALSE(s.twin.has_value());
    EXPECT_FALSE(s.ar.has_value());
    EXPECT_FALSE(s.real.rgb.empty());
  }
  EXPECT_EQ(pipeline.frames(), 3u);
}

TEST(CameraPipeline, PassesEverySampleOnToTheNextSink) {
  struct Counter : sim::SimSink {
    int camera = 0, truth = 0;
    void OnCamera(const sim::CameraEvent&) override { ++camera; }
    void OnGroundTruth(const sim::GroundTruthEvent&) override { ++truth; }
  } counter;
  LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 0.5);
  ClosedLoop loop(loop_config);
  CameraPipeline pipeline(loop, {}, nullptr, &counter);
  while (loop.Step(&pipeline)) {
  }
  EXPECT_EQ(counter.camera, 8);  // 15 Hz over [0, 0.5) s
  EXPECT_EQ(counter.truth, 50);  // 100 Hz
  EXPECT_EQ(pipeline.frames(), 8u);
}

TEST(CameraPipeline, TwinShowsTheAgentsInstanceWhereTheAgentStandsAheadOfTheEgo) {
  // A scenario file given by path, outside deploy/: a car parked 1.2 m ahead.
  const std::string path = WriteParkedCarScenario("ahead", 1.2);
  LoopConfig loop_config = CameraLoop(path, 0.5);
  ClosedLoop loop(loop_config);
  ASSERT_EQ(loop.runner().agents().size(), 1u);
  const scenario::AgentState& agent = loop.runner().agents()[0];
  const Eigen::Vector3d p_virtual_agent(agent.pose.x, agent.pose.y, agent.size.z() / 2);
  std::vector<CameraSample> samples;
  CameraPipeline pipeline(loop, {}, [&](const CameraSample& s) { samples.push_back(s); });
  while (loop.Step(&pipeline)) {
  }
  ASSERT_EQ(samples.size(), 8u);
  for (const CameraSample& s : samples) {
    ASSERT_TRUE(s.twin.has_value());
    ASSERT_EQ(s.agent_instances, std::vector<std::uint16_t>{agent.instance});
    const std::optional<cv::Point> pixel = PixelInTwin(*s.twin, pipeline.virtual_camera(), p_virtual_agent);
    ASSERT_TRUE(pixel.has_value()) << "the agent's centre is not in the twin's view";
    EXPECT_EQ(s.twin->frame.instances.at<std::uint16_t>(*pixel), agent.instance);
    // The physical world has no agents: the real image shows the road there.
    const int m = s.twin->overscan_px;
    EXPECT_NE(s.real.instances.at<std::uint16_t>(pixel->y - m, pixel->x - m), agent.instance);
  }
}

// The same car made physical: the real camera sees it (its mesh in the physical world, with the
// physical livery), the twin does not draw it and synthesis is given no object to paste.
TEST(CameraPipeline, APhysicalAgentIsInTheRealImageAndNotInTheTwin) {
  const std::string path = WriteParkedCarScenario("physical", 1.2, /*physical=*/true);
  LoopConfig loop_config = CameraLoop(path, 0.5);
  ClosedLoop loop(loop_config);
  ASSERT_EQ(loop.runner().agents().size(), 1u);
  ASSERT_EQ(loop.physical_sim().agent_count(), 1u);
  const scenario::AgentState& agent = loop.runner().agents()[0];
  ASSERT_TRUE(agent.physical);
  // Its id in the physical world's instance buffers: the first after the physical world's objects.
  const world::InstanceId physical_instance = scenario::FirstAgentInstance(loop.physical());
  const Eigen::Vector3d p_virtual_agent(agent.pose.x, agent.pose.y, agent.size.z() / 2);
  std::vector<CameraSample> samples;
  CameraPipeline pipeline(loop, {}, [&](const CameraSample& s) { samples.push_back(s); });
  while (loop.Step(&pipeline)) {
  }
  ASSERT_EQ(samples.size(), 8u);
  for (const CameraSample& s : samples) {
    ASSERT_TRUE(s.twin.has_value());
    EXPECT_TRUE(s.agent_instances.empty());
    const std::optional<cv::Point> pixel = PixelInTwin(*s.twin, pipeline.virtual_camera(), p_virtual_agent);
    ASSERT_TRUE(pixel.has_value()) << "the agent's centre is not in the view";
    EXPECT_EQ(cv::countNonZero(s.twin->frame.instances == agent.instance), 0);
    EXPECT_NE(s.twin->frame.instances.at<std::uint16_t>(*pixel), agent.instance);
    // The physical world is the twin moved by its calibration offset only (as_built false), and
    // the agent stands at X_physical_virtual * its twin pose: the same pixel, less the overscan.
    const int m = s.twin->overscan_px;
    EXPECT_EQ(s.real.instances.at<std::uint16_t>(pixel->y - m, pixel->x - m), physical_instance);
    EXPECT_GT(cv::countNonZero(s.real.instances == physical_instance), 500);
  }
}

TEST(CameraPipeline, RendersTheTwinFromThePoseTheCallerGives) {
  const std::string path = WriteParkedCarScenario("turned", 1.2);
  LoopConfig loop_config = CameraLoop(path, 0.2);
  ClosedLoop loop(loop_config);
  const world::InstanceId agent = loop.runner().agents()[0].instance;
  std::vector<CameraSample> samples;
  CameraPipeline pipeline(loop, {}, [&](const CameraSample& s) { samples.push_back(s); });
  // Turned round: the parked car is behind the camera.
  const Eigen::Isometry3d turn(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  pipeline.SetPoseSource([&](Nanoseconds, const Eigen::Isometry3d& X_true) { return X_true * turn; });
  while (loop.Step(&pipeline)) {
  }
  ASSERT_FALSE(samples.empty());
  for (const CameraSample& s : samples) {
    ASSERT_TRUE(s.twin.has_value());
    EXPECT_TRUE(s.twin->X_virtual_base.isApprox(s.X_virtual_base_true * turn));
    EXPECT_EQ(cv::countNonZero(s.twin->frame.instances == agent), 0);
  }
}

TEST(CameraPipeline, NoRegistrationAndNcMaafDifferOnlyWhereTheObjectsArePasted) {
  // One drive, two AR stages chained (each its own twin and Synthesizer), both rendering the
  // twin from a pose 2 degrees off in yaw, as a colocation error would.
  LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 1.0);
  ClosedLoop loop(loop_config);
  const Eigen::Isometry3d yaw_error(Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitZ()));
  const auto with_error = [&](Nanoseconds, const Eigen::Isometry3d& X_true) { return X_true * yaw_error; };
  std::vector<CameraSample> truth, none, svr;
  CameraPipelineConfig none_config, svr_config;
  none_config.synthesis = NoRegistration();
  svr_config.synthesis = Svr();
  CameraPipeline svr_stage(loop, svr_config, [&](const CameraSample& s) { svr.push_back(s); });
  CameraPipeline none_stage(loop, none_config, [&](const CameraSample& s) { none.push_back(s); }, &svr_stage);
  CameraPipeline truth_stage(loop, {}, [&](const CameraSample& s) { truth.push_back(s); }, &none_stage);
  svr_stage.SetPoseSource(with_error);
  none_stage.SetPoseSource(with_error);
  while (loop.Step(&truth_stage)) {
  }
  ASSERT_EQ(none.size(), 15u);
  ASSERT_EQ(svr.size(), none.size());
  // The compositor feathers inwards and shows alpha >= 0.5 in object_mask: pixels just
  // inside the pasted mask's edge change without being in object_mask.
  const int edge_px = static_cast<int>(std::ceil(synthesis::CompositorConfig{}.feather_px)) + 1;
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * edge_px + 1, 2 * edge_px + 1));
  double iou_none = 0, iou_svr = 0;
  int differing_frames = 0;
  for (std::size_t k = 0; k < none.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    ASSERT_TRUE(none[k].ar && svr[k].ar);
    EXPECT_EQ(cv::norm(none[k].real.rgb, svr[k].real.rgb, cv::NORM_INF), 0) << "the same real frame";
    EXPECT_EQ(none[k].ar->report.transform_source, synthesis::TransformSource::kNotRequested);
    EXPECT_EQ(svr[k].ar->report.matcher, "nc");
    cv::Mat pasted_none, pasted_svr;
    cv::dilate(none[k].ar->object_mask, pasted_none, grow);
    cv::dilate(svr[k].ar->object_mask, pasted_svr, grow);
    ASSERT_GT(cv::countNonZero(none[k].ar->object_mask), 0) << "the lead car is in view";
    // Outside where each pasted its objects, each AR image is the real one ...
    EXPECT_EQ(cv::countNonZero(Differs(none[k].ar->ar_rgb, none[k].real.rgb) & ~pasted_none), 0);
    EXPECT_EQ(cv::countNonZero(Differs(svr[k].ar->ar_rgb, svr[k].real.rgb) & ~pasted_svr), 0);
    // ... so the two differ only inside the union of the pasted regions.
    const cv::Mat differ = Differs(none[k].ar->ar_rgb, svr[k].ar->ar_rgb);
    EXPECT_EQ(cv::countNonZero(differ & ~(pasted_none | pasted_svr)), 0);
    differing_frames += cv::countNonZero(differ) > 0;
    // Where the car belongs: the twin from the true pose (the physical world is the twin
    // moved rigidly, so its image is the real one's).
    const int m = truth[k].twin->overscan_px;
    const cv::Rect central(m, m, 320, 240);
    const cv::Mat truth_mask = AgentMask(truth[k].twin->frame.instances(central), truth[k].agent_instances);
    iou_none += IoU(none[k].ar->object_mask, truth_mask) / static_cast<double>(none.size());
    iou_svr += IoU(svr[k].ar->object_mask, truth_mask) / static_cast<double>(svr.size());
  }
  EXPECT_EQ(differing_frames, static_cast<int>(none.size()));
  // NC + MAAF registers the twin onto the real image; without registration the car stays
  // where the yaw error put it: 2 degrees are 8 px at fx = 228.5 px, on a car some 60 px
  // wide (0.22 m at 0.8 m), an IoU of about (60 - 8) / (60 + 8) = 0.76.
  EXPECT_LT(iou_none, 0.85);
  EXPECT_GT(iou_svr, 0.9) << "no registration " << iou_none << ", NC + MAAF " << iou_svr;
}

TEST(CameraPipeline, IsDeterministicForASeed) {
  const auto run = [](std::uint64_t seed) {
    LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 0.5);
    loop_config.as_built = true;  // the physical world's own look, camera noise included
    sim::ApplyNoise(seed, sim::NoisePreset::kRealistic, loop_config.sim);
    CameraPipelineConfig config;
    config.synthesis = Svr();
    std::vector<std::vector<std::uint8_t>> bytes;
    const auto append = [&](const cv::Mat& image) {
      const cv::Mat continuous = image.clone();
      bytes.emplace_back(continuous.datastart, continuous.dataend);
    };
    for (const CameraSample& s : Drive(loop_config, config)) {
      append(s.real.rgb);
      append(s.twin->frame.rgb);
      append(s.twin->frame.instances);
      append(s.ar->ar_rgb);
      append(s.ar->object_mask);
    }
    return bytes;
  };
  const auto first = run(1);
  ASSERT_EQ(first.size(), 8u * 5u);
  EXPECT_TRUE(first == run(1));
  EXPECT_FALSE(first == run(2)) << "the seed selects the camera noise";
}

TEST(CameraPipeline, LabelsTheRouteCommandAndTheDriversDecision) {
  // turns: the route turns at the first intersection; a tiny camera keeps the long drive fast.
  LoopConfig loop_config = CameraLoop(Shipped("turns.yaml"), 0);
  loop_config.rest_s = 0.5;
  loop_config.sim.camera_model.width = 32;
  loop_config.sim.camera_model.height = 24;
  loop_config.sim.camera_model.fx = loop_config.sim.camera_model.fy = 27.7;
  loop_config.sim.camera_model.cx = 15.5;
  loop_config.sim.camera_model.cy = 11.5;
  ClosedLoop loop(loop_config);
  bool rested = false, turn_announced = false, driver_followed = false;
  CameraPipelineConfig config;
  config.virtual_overscan_px = 0;
  CameraPipeline pipeline(loop, config, [&](const CameraSample& s) {
    if (s.time_s < loop_config.rest_s) {
      rested = true;
      EXPECT_EQ(s.decision.reason, "") << "no decision while resting";
      return;
    }
    EXPECT_FALSE(s.decision.reason.empty());
    if (s.route.command != scenario::HighLevelCommand::kFollowLane) {
      turn_announced = true;
      EXPECT_FALSE(s.route.junction.empty());
      driver_followed = driver_followed || s.decision.command == s.route.command;
    }
  });
  while (!driver_followed && loop.Step(&pipeline)) {
  }
  EXPECT_TRUE(rested);
  EXPECT_TRUE(turn_announced);
  EXPECT_TRUE(driver_followed) << "the expert follows the command the route planner gives";
}

TEST(CameraPipeline, DefaultsAreTheServicesOwn) {
  const CameraPipelineConfig config;
  EXPECT_EQ(config.virtual_overscan_px, virtual_world::VirtualWorldConfig{}.camera_overscan_px);
  EXPECT_EQ(config.announce_distance_m, policy::PolicyNodeConfig{}.announce_distance_m);
}

TEST(CameraPipeline, RefusesALoopWithoutCameraAndABadConfig) {
  LoopConfig loop_config = CameraLoop(Shipped("car_following.yaml"), 0.1);
  loop_config.sim.camera.enabled = false;
  {
    ClosedLoop loop(loop_config);
    try {
      CameraPipeline pipeline(loop, {}, nullptr);
      FAIL() << "no camera accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("LoopConfig.sim.camera.enabled is false"));
    }
  }
  loop_config.sim.camera.enabled = true;
  ClosedLoop loop(loop_config);
  CameraPipelineConfig config;
  config.virtual_overscan_px = 600;
  try {
    CameraPipeline pipeline(loop, config, nullptr);
    FAIL() << "overscan 600 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("virtual_overscan_px must be in [0, 512] px (got 600)"));
  }
}

}  // namespace
}  // namespace svr::eval
