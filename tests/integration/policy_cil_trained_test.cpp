// The learned policy end to end, as a user runs it: a dataset folder (DatasetWriter) ->
// the trainer (cil::Train, what `svr train` runs) -> model.pt -> the policy node's cil driver
// over DDS. The dataset teaches one thing a network can learn in seconds: brake for a red box
// in view, drive on without one. Fresh scenes sent as camera images must then come back as
// braking and driving commands: the trained weights, not the plumbing alone, decide.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_msgs/msg/Odometry.h"
#include "policy_node.h"
#include "sensor_msgs/msg/Image.h"
#include "svr/base/time.h"
#include "svr/cil/input.h"
#include "svr/cil/trainer.h"
#include "svr/cil/training_dataset.h"
#include "svr/dataset/dataset_writer.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "ego_pose_stream.h"
#include "scratch_dir.h"
#include "test_domain.h"

namespace svr::testing {
namespace {

using namespace std::chrono_literals;

constexpr int kBoxPx = 48;

/// A 320 x 240 RGB scene: a grey ground of random level and gradient, a blue box always
/// (a distractor), and a red box in the crop when @p obstacle.
cv::Mat Scene(std::mt19937_64& rng, bool obstacle) {
  cv::Mat rgb(cil::kCameraHeight, cil::kCameraWidth, CV_8UC3);
  const int level = std::uniform_int_distribution<int>(60, 160)(rng);
  const int slope = std::uniform_int_distribution<int>(-40, 40)(rng);
  for (int row = 0; row < rgb.rows; ++row) rgb.row(row).setTo(cv::Scalar::all(level + slope * row / rgb.rows));
  std::uniform_int_distribution<int> x(0, cil::kCameraWidth - kBoxPx);
  std::uniform_int_distribution<int> y(cil::kCropTop, cil::kCropTop + cil::kCropHeight - kBoxPx);
  const cv::Rect blue(x(rng), y(rng), kBoxPx, kBoxPx);
  rgb(blue).setTo(cv::Scalar(40, 40, 255));
  if (obstacle) {
    cv::Rect red;
    do {
      red = cv::Rect(x(rng), y(rng), kBoxPx, kBoxPx);
    } while ((red & blue).area() > 0);
    rgb(red).setTo(cv::Scalar(255, 40, 40));
  }
  return rgb;
}

/// @p frames frames, every other with the red box: brake 1 and throttle 0 with it, throttle
/// 0.6 without, follow lane at 0.3 m/s throughout.
std::string WriteDataset(const std::string& dir, int frames) {
  std::mt19937_64 rng(5);
  dataset::DatasetWriter writer(dir);
  for (int i = 0; i < frames; ++i) {
    const bool obstacle = i % 2 == 0;
    dataset::DatasetRow row;
    row.time_ns = row.image_stamp_ns = static_cast<std::int64_t>(i) * 100'000'000;
    row.throttle = obstacle ? 0.0 : 0.6;
    row.brake = obstacle ? 1.0 : 0.0;
    row.speed_mps = 0.3;
    row.drive_source = 2;
    cv::Mat bgr;
    cv::cvtColor(Scene(rng, obstacle), bgr, cv::COLOR_RGB2BGR);
    writer.Write(bgr, row);
  }
  writer.Commit("source: policy_cil_trained_test");
  return dir;
}

std::string TrainModel(const std::string& data, const std::string& out) {
  cil::TrainerConfig config;
  config.network.width_multiplier = 0.0625;
  // The test teaches the brake, which CIL's weights (0.05) barely train in a few hundred steps.
  config.loss.steer_weight = 0.1;
  config.loss.throttle_weight = 0.45;
  config.loss.brake_weight = 0.45;
  config.training.batch_size = 16;
  config.training.learning_rate = 2e-3;
  config.training.iterations = 300;
  config.training.validation_fraction = 0.2;
  config.training.validation_block_frames = 10;
  config.training.validate_every = 300;
  config.training.checkpoint_every = 300;
  config.training.progress_every = 100;
  config.training.augmentation.enabled = false;
  cil::TrainOptions options;
  options.output_dir = out;
  const cil::TrainResult result = cil::Train(config, cil::LoadTrainingDatasets({data}), options);
  EXPECT_TRUE(result.finished);
  return result.model_path;
}

TEST(PolicyCilTrained, ANetworkTrainedOnADatasetBrakesForTheObstacleOverDds) {
  UsePrivateDomain();
  const ScratchDir scratch("svr_policy_cil_trained_", "run");
  const std::string model = TrainModel(WriteDataset(scratch.Path("data"), 160), scratch.Path("model"));
  ASSERT_FALSE(model.empty());

  dds::NodeOptions options;
  options.name = "svr_policy";
  options.heartbeat_period = 0ms;
  dds::Node node(options);  // system clock: image stamps and node time agree
  policy::PolicyNodeConfig config =
      policy::PolicyNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/policy.yaml");
  config.driver = "cil";
  config.cil.model_path = model;
  policy::PolicyNode policy(node, config);

  dds::NodeOptions peer_options;
  peer_options.name = "camera_and_observer";
  dds::Node peer(peer_options);
  auto camera = peer.CreatePublisher<sensor_msgs::msg::Image>(config.cil.image_topic, dds::QosOf(config.cil.image_topic));
  std::mutex mutex;
  std::vector<svr_msgs::msg::DriveCommand> received;
  auto commands = peer.CreateSubscription<svr_msgs::msg::DriveCommand>(
      dds::topics::kDriveCommand, dds::QosOf(dds::topics::kDriveCommand),
      [&](const svr_msgs::msg::DriveCommand& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(message);
      });

  std::atomic<bool> stop{false};
  std::thread runner([&] { policy.Run(stop); });
  EgoPoseStream pose(peer, 0.3);  // the route command needs a fresh pose
  ASSERT_TRUE(WaitUntil([&] { return camera->MatchedReaders() > 0 && commands->MatchedWriters() > 0; }, 10s));

  // Fresh scenes (another seed than the dataset's), alternating; the command after each.
  std::mt19937_64 rng(77);
  constexpr int kScenes = 12;
  int braked_for_obstacle = 0, drove_on_clear = 0;
  for (int i = 0; i < kScenes; ++i) {
    const bool obstacle = i % 2 == 0;
    const Nanoseconds image_ns = SystemNowNs();
    camera->Publish(msgs::ToImageMsg(Scene(rng, obstacle), "rgb8", msgs::MakeHeader(image_ns, dds::frames::kCamera)));
    // The decision on this image: the first command stamped at or after it (before it, the
    // node brakes at the control rate for want of a fresh image).
    svr_msgs::msg::DriveCommand command;
    ASSERT_TRUE(WaitUntil([&] {
      std::lock_guard<std::mutex> lock(mutex);
      for (const svr_msgs::msg::DriveCommand& c : received) {
        if (msgs::ToNanoseconds(c.header().stamp()) < image_ns) continue;
        command = c;
        return true;
      }
      return false;
    }, 5s)) << "no command after scene " << i;
    {
      std::lock_guard<std::mutex> lock(mutex);
      received.clear();
    }
    EXPECT_EQ(command.source(), svr_msgs::msg::DriveCommand_Constants::SOURCE_POLICY);
    if (obstacle && command.brake() > 0.5F && command.throttle() < 0.05F) ++braked_for_obstacle;
    if (!obstacle && command.throttle() > 0.3F && command.brake() == 0.0F) ++drove_on_clear;
    std::cout << (obstacle ? "obstacle" : "clear   ") << " scene " << i << ": throttle " << command.throttle()
              << ", brake " << command.brake() << "\n";
  }
  stop = true;
  runner.join();
  pose.Stop();
  // All but one of each kind right: the network decides on what the image shows.
  EXPECT_GE(braked_for_obstacle, kScenes / 2 - 1);
  EXPECT_GE(drove_on_clear, kScenes / 2 - 1);
}

}  // namespace
}  // namespace svr::testing
