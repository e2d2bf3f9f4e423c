// The policy node's cil driver over DDS: one DriveCommand (source POLICY) per accepted camera
// image, rgb8 and bgr8 alike; an image of another encoding or size dropped, counted in its
// stats and heartbeat; brakes (only) once the images stop, and nothing once the pose stops
// too, so the gateway's watchdog applies. The model is a seeded small network saved here.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "nav_msgs/msg/Odometry.h"
#include "policy_node.h"
#include "sensor_msgs/msg/Image.h"
#include "svr/base/time.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/DriveCommand.h"
#include "svr_msgs/msg/Heartbeat.h"
#include "ego_pose_stream.h"
#include "test_domain.h"

namespace svr::testing {
namespace {

using namespace std::chrono_literals;

// A seeded random network of @p width_multiplier x CIL's width, saved in a scratch folder.
std::string SaveSmallModel(double width_multiplier = 0.0625) {
  const std::string dir = ::testing::TempDir() + "/policy_cil_test_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  torch::manual_seed(11);
  cil::NetworkConfig config;
  config.width_multiplier = width_multiplier;
  cil::CilNetwork network(config);
  const std::string path = dir + "/policy_w" + std::to_string(width_multiplier) + ".pt";
  cil::SaveModel(network, path);
  return path;
}

struct Received {
  Nanoseconds at_ns = 0;  // system time of arrival
  svr_msgs::msg::DriveCommand command;
};

TEST(PolicyCil, CommandsPerImageDropsBadImagesAndBrakesWhenImagesStop) {
  UsePrivateDomain();
  dds::NodeOptions options;
  options.name = "svr_policy";
  options.heartbeat_period = 200ms;
  dds::Node node(options);  // system clock: image stamps and node time agree
  policy::PolicyNodeConfig config =
      policy::PolicyNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/policy.yaml");
  config.driver = "cil";
  config.cil.model_path = SaveSmallModel();
  policy::PolicyNode policy(node, config);

  dds::NodeOptions peer_options;
  peer_options.name = "camera_and_observer";
  dds::Node peer(peer_options);
  auto camera = peer.CreatePublisher<sensor_msgs::msg::Image>(dds::topics::kArCameraImage,
                                                              dds::QosOf(dds::topics::kArCameraImage));
  std::mutex mutex;
  std::vector<Received> received;
  std::map<std::string, std::uint64_t> counters;
  auto commands = peer.CreateSubscription<svr_msgs::msg::DriveCommand>(
      dds::topics::kDriveCommand, dds::QosOf(dds::topics::kDriveCommand),
      [&](const svr_msgs::msg::DriveCommand& message, const dds::MessageInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back({SystemNowNs(), message});
      });
  auto beats = peer.CreateSubscription<svr_msgs::msg::Heartbeat>(
      dds::topics::kHeartbeat, dds::QosOf(dds::topics::kHeartbeat),
      [&](const svr_msgs::msg::Heartbeat& beat, const dds::MessageInfo&) {
        if (beat.node() != "svr_policy") return;
        std::lock_guard<std::mutex> lock(mutex);
        for (const svr_msgs::msg::Counter& counter : beat.counters()) counters[counter.name()] = counter.value();
      });

  std::atomic<bool> stop{false};
  std::thread runner([&] { policy.Run(stop); });
  // The pose at 50 Hz all along until told to stop (the route command needs it).
  EgoPoseStream pose(peer, 0.3);
  ASSERT_TRUE(WaitUntil([&] { return camera->MatchedReaders() > 0 && commands->MatchedWriters() > 0; }, 10s));

  cv::Mat pixels(240, 320, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(pixels, cv::RNG::UNIFORM, 0, 256);
  auto send = [&](const cv::Mat& image, const std::string& encoding) {
    camera->Publish(msgs::ToImageMsg(image, encoding, msgs::MakeHeader(SystemNowNs(), dds::frames::kCamera)));
  };
  // 1. 20 images at 10 Hz, rgb8 and bgr8 alternating: one command each.
  constexpr int kImages = 20;
  const Nanoseconds first_image_ns = SystemNowNs();
  for (int i = 0; i < kImages; ++i) {
    send(pixels, i % 2 == 0 ? "rgb8" : "bgr8");
    std::this_thread::sleep_for(100ms);
  }
  const Nanoseconds last_image_ns = SystemNowNs() - 100'000'000;
  // 2. A wrong encoding and a wrong size: dropped, no command.
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(128));
  send(grey, "mono8");
  const cv::Mat small(120, 160, CV_8UC3, cv::Scalar(1, 2, 3));
  send(small, "rgb8");
  EXPECT_TRUE(WaitUntil([&] {
    const policy::PolicyRunStats stats = policy.Stats();
    return stats.images_wrong_encoding == 1 && stats.images_wrong_size == 1;
  }));
  // 3. No more images, the pose still fresh: brakes only, at the control rate.
  std::this_thread::sleep_for(1000ms);
  const Nanoseconds brakes_until_ns = SystemNowNs();
  // 4. No pose either: nothing at all.
  pose.Stop();
  std::this_thread::sleep_for(1000ms);
  const Nanoseconds silent_from_ns = SystemNowNs() - 400'000'000;  // the pose is 0.5 s stale by then

  const policy::PolicyRunStats stats = policy.Stats();
  EXPECT_EQ(stats.images_accepted, static_cast<std::uint64_t>(kImages));
  EXPECT_EQ(stats.images_wrong_encoding, 1U);
  EXPECT_EQ(stats.images_wrong_size, 1U);
  EXPECT_GE(stats.cil.decisions, static_cast<std::uint64_t>(kImages - 1));  // the worker may merge two
  EXPECT_LE(stats.cil.decisions, static_cast<std::uint64_t>(kImages + 1));  // + a pose-triggered first one
  EXPECT_GT(stats.cil.decide_p50_ms, 0.0);
  EXPECT_TRUE(WaitUntil([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return counters["camera image wrong_encoding"] == 1 && counters["camera image wrong_size"] == 1 &&
           counters["camera image accepted"] == static_cast<std::uint64_t>(kImages);
  }))
      << "the heartbeat does not show the dropped images";

  stop = true;
  runner.join();
  std::lock_guard<std::mutex> lock(mutex);
  int while_images = 0;
  int braking = 0;
  for (const Received& r : received) {
    EXPECT_EQ(r.command.source(), svr_msgs::msg::DriveCommand_Constants::SOURCE_POLICY);
    if (r.at_ns >= first_image_ns && r.at_ns <= last_image_ns + 150'000'000) ++while_images;
    // 0.25 s max age after the last image, and a control period (50 ms) of slack.
    if (r.at_ns > last_image_ns + 400'000'000 && r.at_ns <= brakes_until_ns) {
      ++braking;
      EXPECT_EQ(r.command.brake(), 1.0F);
      EXPECT_EQ(r.command.throttle(), 0.0F);
      EXPECT_EQ(r.command.steer(), 0.0F);
    }
    EXPECT_LT(r.at_ns, silent_from_ns) << "a command without a fresh pose";
  }
  // One per image: 20, give or take the first (an image may land before the first decision)
  // and a merged pair.
  EXPECT_GE(while_images, kImages - 2);
  EXPECT_LE(while_images, kImages + 2);
  // About 20 Hz x (1.0 s - 0.3 s) of brakes.
  EXPECT_GE(braking, 8);
}

TEST(PolicyCil, AMissingModelIsAClearErrorAtStart) {
  UsePrivateDomain();
  dds::NodeOptions options;
  options.name = "svr_policy";
  dds::Node node(options);
  policy::PolicyNodeConfig config =
      policy::PolicyNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/policy.yaml");
  config.driver = "cil";
  EXPECT_THROW(
      {
        try {
          policy::PolicyNode policy(node, config);
        } catch (const std::invalid_argument& error) {
          EXPECT_NE(std::string(error.what()).find("driver cil needs a model"), std::string::npos) << error.what();
          throw;
        }
      },
      std::invalid_argument);
}

}  // namespace
}  // namespace svr::testing
