// `svr bag export` as a user runs it: a small closed-loop bag in, PNGs + index.csv +
// dataset.yaml out, and exit code 2 (with a message) for each kind of bad request.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "test_process.h"

namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kMs = 1'000'000;

class CliBagExport : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = std::filesystem::path(::testing::TempDir()) / ("svr_cli_bag_export_" + std::to_string(::getpid()));
    std::filesystem::remove_all(root_);
    std::filesystem::create_directories(root_);
  }
  void TearDown() override { std::filesystem::remove_all(root_); }

  /// 30 real-camera images 64x48 at 15 Hz (2 s), drive commands at 20 Hz (unless
  /// @p commands is false) and both odometries at 50 Hz for the whole time. With commands,
  /// every frame is exportable.
  std::string MakeBag(bool commands = true) {
    svr::bag::BagWriterConfig config;
    config.directory = Path("bag");
    svr::bag::BagWriter writer(config);
    writer.AddTopic({"/svr/real/camera/image", "sensor_msgs/msg/Image", "cdr", ""});
    writer.AddTopic({"/svr/drive/cmd", "svr_msgs/msg/DriveCommand", "cdr", ""});
    writer.AddTopic({"/svr/real/wheel_odom", "nav_msgs/msg/Odometry", "cdr", ""});
    writer.AddTopic({"/svr/coloc/virtual_odom", "nav_msgs/msg/Odometry", "cdr", ""});
    // 10 ms steps, in time order: odometry every 2nd, commands every 5th, images every ~6.67th.
    int image = 0;
    for (int step = 0; step < 200; ++step) {
      const std::int64_t t = kT0 + step * 10 * kMs;
      if (step % 2 == 0) {
        nav_msgs::msg::Odometry odom;
        odom.pose().pose().orientation().w(1.0);
        odom.twist().twist().linear().x(1.5);
        writer.Write("/svr/real/wheel_odom", t, svr::dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom));
        writer.Write("/svr/coloc/virtual_odom", t, svr::dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(odom));
      }
      if (commands && step % 5 == 0) {
        svr_msgs::msg::DriveCommand command;
        command.steer(0.5F);
        command.command(svr_msgs::msg::DriveCommand_Constants::COMMAND_LEFT);
        writer.Write("/svr/drive/cmd", t, svr::dds::EncodeCdr<svr_msgs::msg::DriveCommandPubSubType>(command));
      }
      if (step * 3 >= image * 20 && step > 0) {  // 15 Hz: every 66.7 ms
        std_msgs::msg::Header header;
        header.stamp(svr::msgs::ToTimeMsg(t));
        cv::Mat rgb(48, 64, CV_8UC3, cv::Scalar(image, 100, 200));
        sensor_msgs::msg::Image message = svr::msgs::ToImageMsg(rgb, "rgb8", header);
        writer.Write("/svr/real/camera/image", t, svr::dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(message));
        ++image;
      }
    }
    writer.Close();
    return config.directory;
  }

  std::string Path(const std::string& name) const { return (root_ / name).string(); }

 private:
  std::filesystem::path root_;
};

std::size_t Lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

TEST_F(CliBagExport, WritesTheDatasetAndRefusesBadRequestsWithExitCode2) {
  const std::string bag = MakeBag();
  const std::string out = Path("dataset");
  const auto ok = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + out + " --size 32x24");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("wrote " + out + ": 30 frames from /svr/real/camera/image (30 images in range)"));
  EXPECT_THAT(ok.output, ContainsRegex("/svr/virtual/scenario_state +0 messages  \\(not in the bag\\)"));
  EXPECT_EQ(Lines(out + "/index.csv"), 31U);  // header + 30
  EXPECT_TRUE(std::filesystem::exists(out + "/dataset.yaml"));
  const cv::Mat last = cv::imread(out + "/images/000029.png");
  ASSERT_FALSE(last.empty());
  EXPECT_EQ(last.cols, 32);
  EXPECT_EQ(last.rows, 24);
  EXPECT_EQ(last.at<cv::Vec3b>(0, 0), cv::Vec3b(200, 100, 29));  // BGR of RGB (29, 100, 200)
  EXPECT_FALSE(std::filesystem::exists(out + "/images/000030.png"));

  // A time range: images from 1.0 s to before 1.5 s.
  const auto range = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + Path("range") + " --start 1 --end 1.5");
  ASSERT_EQ(range.exit_code, 0) << range.output;
  EXPECT_EQ(Lines(Path("range") + "/index.csv"), 1U + 8U);  // images at 1.00, 1.07, ... 1.47 s

  const auto existing = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + out);
  EXPECT_EQ(existing.exit_code, 2) << existing.output;
  EXPECT_THAT(existing.output, HasSubstr("already exists and is not empty; a dataset is never overwritten"));

  const auto missing = svr::testing::RunCommand(kSvr + " bag export " + Path("no_such_bag") + " " + Path("o1"));
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("bag '" + Path("no_such_bag") + "' does not exist"));
  EXPECT_FALSE(std::filesystem::exists(Path("o1")));

  const auto size = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + Path("o2") + " --size 200by88");
  EXPECT_EQ(size.exit_code, 2) << size.output;
  EXPECT_THAT(size.output, HasSubstr("--size '200by88': expected WIDTHxHEIGHT in pixels"));

  const auto age = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + Path("o3") + " --max-age -1");
  EXPECT_EQ(age.exit_code, 2) << age.output;

  const auto topic = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + Path("o4") + " --image-topic /nope");
  EXPECT_EQ(topic.exit_code, 2) << topic.output;
  EXPECT_THAT(topic.output, HasSubstr("has no image topic /nope (its image topics: /svr/real/camera/image)"));

  const auto usage = svr::testing::RunCommand(kSvr + " bag export " + bag);
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
}

TEST_F(CliBagExport, ExitsNonZeroWhenEveryFrameIsSkipped) {
  const std::string bag = MakeBag(/*commands=*/false);
  const auto none = svr::testing::RunCommand(kSvr + " bag export " + bag + " " + Path("none"));
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_THAT(none.output, ContainsRegex("skipped no_drive_command +30"));
  EXPECT_THAT(none.output, ContainsRegex("/svr/drive/cmd +0 messages  \\(not in the bag\\)"));
  EXPECT_THAT(none.output, HasSubstr("no frame written"));
}

}  // namespace
