// The datasets offline from a bag (svr/eval/bag_datasets.h): a bag written here from a drive of
// the loop harness (real camera, the twin's renders and instances, obstacles, drive commands,
// odometry, as the services publish them) becomes the real, virtual, no-registration and SVR
// variants; labels are the recorded drive commands; bad bags and bad messages get a clear
// error or a count.

#include "svr/eval/bag_datasets.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/bag/bag_writer.h"
#include "svr/dds/cdr.h"
#include "svr/eval/camera_pipeline.h"
#include "svr/eval/closed_loop.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"

namespace svr::eval {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("svr_bag_datasets_" + name);
  fs::remove_all(dir);
  return dir.string();
}

struct BagFaults {
  bool instances = true;          // write /svr/virtual/camera/instances
  int mono_real_frame = -1;       // this real frame goes out as mono8
  int garbage_command_frame = -1; // this frame's drive command is not CDR
};

// car_following for 2 s with the camera at 10 Hz: per frame the drive command in force, both
// odometries, the obstacles, the real image and the twin's image and instances, all received
// at the frame's stamp. @returns the frames written.
int WriteBag(const std::string& dir, const BagFaults& faults = {}) {
  LoopConfig config;
  config.scenario_path = Shipped("car_following.yaml");
  config.sim = LoopConfig::TruthOnly();
  config.sim.camera.enabled = true;
  config.sim.camera.rate_hz = 10;
  config.start_at_rest = false;
  config.duration_s = 2.0;
  ClosedLoop loop(config);
  bag::BagWriterConfig writer_config;
  writer_config.directory = dir;
  bag::BagWriter writer(writer_config);
  writer.AddTopic({"/svr/real/camera/image", "sensor_msgs/msg/Image", "cdr", ""});
  writer.AddTopic({"/svr/virtual/camera/image", "sensor_msgs/msg/Image", "cdr", ""});
  if (faults.instances) writer.AddTopic({"/svr/virtual/camera/instances", "sensor_msgs/msg/Image", "cdr", ""});
  writer.AddTopic({"/svr/virtual/obstacles", "svr_msgs/msg/ObstacleArray", "cdr", ""});
  writer.AddTopic({"/svr/drive/cmd", "svr_msgs/msg/DriveCommand", "cdr", ""});
  writer.AddTopic({"/svr/real/wheel_odom", "nav_msgs/msg/Odometry", "cdr", ""});
  writer.AddTopic({"/svr/coloc/virtual_odom", "nav_msgs/msg/Odometry", "cdr", ""});
  int frames = 0;
  CameraPipeline pipeline(loop, {}, [&](const CameraSample& s) {
    const std::int64_t t = s.stamp_ns;
    const auto header = msgs::MakeHeader(t, "camera");
    svr_msgs::msg::DriveCommand command;
    command.header(header);
    command.steer(static_cast<float>(s.decision.actuators.steer));
    command.throttle(static_cast<float>(s.decision.actuators.throttle));
    command.brake(static_cast<float>(s.decision.actuators.brake));
    command.source(svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT);
    if (frames == faults.garbage_command_frame) {
      writer.Write("/svr/drive/cmd", t, std::vector<std::uint8_t>{1, 2, 3});
    } else {
      writer.Write("/svr/drive/cmd", t, dds::EncodeCdr<svr_msgs::msg::DriveCommandPubSubType>(command));
    }
    const Eigen::Isometry3d X = s.X_virtual_base_true;
    const auto odom = msgs::ToOdometryMsg(msgs::MakeHeader(t, "virtual"), "base", X,
                                          Eigen::Vector3d(s.ego.speed, 0, 0), Eigen::Vector3d::Zero());
    writer.Write("/svr/real/wheel_odom", t, dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom));
    writer.Write("/svr/coloc/virtual_odom", t, dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom));
    svr_msgs::msg::ObstacleArray obstacles;
    for (const std::uint16_t id : s.agent_instances) {
      svr_msgs::msg::Obstacle obstacle;
      obstacle.instance(id);
      obstacles.obstacles().push_back(obstacle);
    }
    writer.Write("/svr/virtual/obstacles", t, dds::EncodeCdr<svr_msgs::msg::ObstacleArrayPubSubType>(obstacles));
    cv::Mat real = s.real.rgb;
    std::string encoding = "rgb8";
    if (frames == faults.mono_real_frame) {
      real = cv::Mat(s.real.rgb.rows, s.real.rgb.cols, CV_8UC1, cv::Scalar(80));
      encoding = "mono8";
    }
    writer.Write("/svr/real/camera/image", t,
                 dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(msgs::ToImageMsg(real, encoding, header)));
    writer.Write("/svr/virtual/camera/image", t + 1'000'000,
                 dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(msgs::ToImageMsg(s.twin->frame.rgb, "rgb8", header)));
    if (faults.instances) {
      writer.Write("/svr/virtual/camera/instances", t + 1'000'000,
                   dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(
                       msgs::ToImageMsg(s.twin->frame.instances, "16UC1", header)));
    }
    ++frames;
  });
  while (loop.Step(&pipeline)) {
  }
  writer.Close();
  return frames;
}

BagSynthesisOptions Options(const std::string& bag, const std::string& out) {
  BagSynthesisOptions options;
  options.bag = bag;
  options.output_dir = out;
  options.synthesis.use_camera_info = false;
  return options;
}

TEST(SynthesizeBagDatasets, WritesTheFourVariantsOfEveryPairedFrameWithTheRecordedLabels) {
  const std::string root = FreshDir("good");
  const int frames = WriteBag(root + "/bag");
  ASSERT_GE(frames, 19);
  const BagSynthesisStats stats = SynthesizeBagDatasets(Options(root + "/bag", root + "/out"));
  EXPECT_EQ(stats.real_frames, static_cast<std::uint64_t>(frames));
  EXPECT_EQ(stats.rejected_images, 0u);
  EXPECT_EQ(stats.decode_failures, 0u);
  // Every real frame but the last finds its render (the last waits for a later virtual frame
  // that never comes: nothing is paired with a stale partner).
  EXPECT_GE(stats.pairing.paired, static_cast<std::uint64_t>(frames - 1));
  for (DatasetVariant v : {DatasetVariant::kVirtual, DatasetVariant::kNoRegistration, DatasetVariant::kSvr}) {
    EXPECT_EQ(stats.variants.at(v).frames, stats.pairing.paired) << VariantName(v);
    EXPECT_EQ(stats.synthesis_failed.count(v) ? stats.synthesis_failed.at(v) : 0u, 0u) << VariantName(v);
  }
  EXPECT_EQ(stats.variants.at(DatasetVariant::kReal).frames, static_cast<std::uint64_t>(frames));

  // The lead car is pasted: the AR images differ from the real ones, and registration moves it.
  int pasted = 0, registered_differently = 0;
  for (std::uint64_t f = 0; f < stats.pairing.paired; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "images/%06llu.png", static_cast<unsigned long long>(f));
    const cv::Mat real = cv::imread(root + "/out/real/" + name);
    const cv::Mat none = cv::imread(root + "/out/no_registration/" + name);
    const cv::Mat svr = cv::imread(root + "/out/svr/" + name);
    const cv::Mat virt = cv::imread(root + "/out/virtual/" + name);
    ASSERT_EQ(virt.size(), real.size()) << "the overscan is cropped";
    pasted += cv::norm(real, none, cv::NORM_INF) > 0;
    registered_differently += cv::norm(none, svr, cv::NORM_INF) > 0;
  }
  EXPECT_EQ(pasted, static_cast<int>(stats.pairing.paired)) << "the lead car is in view all along";
  EXPECT_GT(registered_differently, 0);

  // Labels: the drive commands recorded, EXPERT.
  std::ifstream csv(root + "/out/svr/index.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_THAT(row, HasSubstr(",EXPERT,"));
  EXPECT_TRUE(fs::exists(root + "/out/manifest.yaml"));
}

TEST(SynthesizeBagDatasets, CountsBadMessagesAndRefusesABagWithoutInstancesWritingNothing) {
  const std::string root = FreshDir("faults");
  BagFaults faults;
  faults.mono_real_frame = 5;
  faults.garbage_command_frame = 8;
  const int frames = WriteBag(root + "/bag", faults);
  const BagSynthesisStats stats = SynthesizeBagDatasets(Options(root + "/bag", root + "/out"));
  EXPECT_EQ(stats.rejected_images, 1u) << "the mono8 real frame";
  EXPECT_EQ(stats.decode_failures, 1u) << "the drive command that is not CDR";
  EXPECT_EQ(stats.variants.at(DatasetVariant::kReal).frames, static_cast<std::uint64_t>(frames - 1));

  faults = {};
  faults.instances = false;
  WriteBag(root + "/no_instances", faults);
  EXPECT_THAT([&] { SynthesizeBagDatasets(Options(root + "/no_instances", root + "/out2")); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("has no /svr/virtual/camera/instances")));
  EXPECT_FALSE(fs::exists(root + "/out2"));
  // Only the real variant needs no virtual stream.
  BagSynthesisOptions real_only = Options(root + "/no_instances", root + "/out3");
  real_only.variants = {DatasetVariant::kReal};
  EXPECT_EQ(SynthesizeBagDatasets(real_only).variants.at(DatasetVariant::kReal).frames, static_cast<std::uint64_t>(frames));

  BagSynthesisOptions bad = Options(root + "/bag", root + "/out4");
  bad.variants = {DatasetVariant::kEnhancedSvr};
  EXPECT_THAT([&] { SynthesizeBagDatasets(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("enhanced_svr needs the simulator")));
  bad = Options(root + "/missing_bag", root + "/out5");
  EXPECT_THAT([&] { SynthesizeBagDatasets(bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("does not exist")));
  EXPECT_THAT([&] { SynthesizeBagDatasets(Options(root + "/bag", root + "/out")); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("already exists")));
}

}  // namespace
}  // namespace svr::eval
