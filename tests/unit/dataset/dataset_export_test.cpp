#include "svr/dataset/dataset_export.h"
#include "svr/dataset/dataset_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "bag_test_util.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "svr/dds/cdr.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_writer.h"
#include "svr_msgs/msg/CollisionEventPubSubTypes.h"
#include "svr_msgs/msg/DriveCommandPubSubTypes.h"
#include "svr_msgs/msg/RouteCommandPubSubTypes.h"
#include "svr_msgs/msg/ScenarioStatePubSubTypes.h"

namespace svr::dataset {
namespace {
namespace test = bag::test;
using bag::BagWriter;
using bag::BagWriterConfig;

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kImagePeriodNs = 66'666'667;  // 15 Hz
constexpr std::int64_t kImageStartNs = 100 * kMs;
constexpr std::int64_t kDrivePeriodNs = 50 * kMs;     // 20 Hz
constexpr std::int64_t kDriveStartNs = 120 * kMs;     // after the first image: it has no command
constexpr int kDriveCount = 16;                       // last at 870 ms: images after 1070 ms are stale
constexpr std::int64_t kOdomPeriodNs = 20 * kMs;      // 50 Hz
constexpr int kImages = 20;                           // 100 ms .. 1367 ms
constexpr int kWidth = 8;
constexpr int kHeight = 6;

const char* kRealImage = "/svr/real/camera/image";
const char* kArImage = "/svr/ar/camera/image";

std::int64_t ImageTime(int i) { return kT0 + kImageStartNs + i * kImagePeriodNs; }
std::int64_t DriveTime(int j) { return kT0 + kDriveStartNs + j * kDrivePeriodNs; }
std::int64_t OdomTime(int k) { return kT0 + k * kOdomPeriodNs; }
float SteerOf(int j) { return -0.5F + 0.0625F * static_cast<float>(j); }  // exact in binary

/// The RGB pixel (r, c) of image i: every frame and position distinct.
cv::Vec3b Pixel(int i, int r, int c, int salt) {
  return {static_cast<std::uint8_t>(10 * i + r), static_cast<std::uint8_t>(20 * c + salt),
          static_cast<std::uint8_t>(200 - i)};
}

cv::Mat Rgb(int i, int salt) {
  cv::Mat rgb(kHeight, kWidth, CV_8UC3);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) rgb.at<cv::Vec3b>(r, c) = Pixel(i, r, c, salt);
  }
  return rgb;
}

struct BagSpec {
  bool ar_images = false;       ///< also write AR images (salt 1) beside the real ones (salt 0)
  bool corrupt = false;         ///< add undecodable drive command, image and odometry messages
  bool tie = false;             ///< a command received at the very ns of image 9, written before it
};

/// A closed-loop bag in miniature: images at 15 Hz, drive commands at 20 Hz that stop at
/// 870 ms, wheel and virtual odometry at 50 Hz, route commands and scenario state at 10 Hz,
/// one ego collision at 700 ms. Written in receive-time order, as the recorder does.
std::string MakeBag(const test::ScratchDir& dir, const BagSpec& spec = {}) {
  bag::BagWriterConfig config;
  config.directory = dir.Path("bag");
  bag::BagWriter writer(config);
  writer.AddTopic({kRealImage, "sensor_msgs/msg/Image", "cdr", ""});
  if (spec.ar_images) writer.AddTopic({kArImage, "sensor_msgs/msg/Image", "cdr", ""});
  writer.AddTopic({"/svr/drive/cmd", "svr_msgs/msg/DriveCommand", "cdr", ""});
  writer.AddTopic({"/svr/real/wheel_odom", "nav_msgs/msg/Odometry", "cdr", ""});
  writer.AddTopic({"/svr/coloc/virtual_odom", "nav_msgs/msg/Odometry", "cdr", ""});
  writer.AddTopic({"/svr/route/command", "svr_msgs/msg/RouteCommand", "cdr", ""});
  writer.AddTopic({"/svr/virtual/scenario_state", "svr_msgs/msg/ScenarioState", "cdr", ""});
  writer.AddTopic({"/svr/virtual/collisions", "svr_msgs/msg/CollisionEvent", "cdr", ""});

  std::vector<std::tuple<std::int64_t, std::string, std::vector<std::uint8_t>>> messages;
  auto add = [&](std::int64_t t, const std::string& topic, std::vector<std::uint8_t> bytes) {
    messages.emplace_back(t, topic, std::move(bytes));
  };
  for (int i = 0; i < kImages; ++i) {
    std_msgs::msg::Header header;
    header.stamp(msgs::ToTimeMsg(ImageTime(i) - 10 * kMs));  // captured 10 ms before it arrived
    header.frame_id("camera_optical_frame");
    sensor_msgs::msg::Image real = msgs::ToImageMsg(Rgb(i, 0), "rgb8", header);
    add(ImageTime(i), kRealImage, dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(real));
    if (spec.ar_images) {
      sensor_msgs::msg::Image ar = msgs::ToImageMsg(Rgb(i, 1), "rgb8", header);
      add(ImageTime(i) + 1, kArImage, dds::EncodeCdr<sensor_msgs::msg::ImagePubSubType>(ar));
    }
  }
  for (int j = 0; j < kDriveCount; ++j) {
    svr_msgs::msg::DriveCommand command;
    command.header().stamp(msgs::ToTimeMsg(DriveTime(j)));
    command.steer(SteerOf(j));
    command.throttle(0.25F);
    command.brake(j == 3 ? 1.0F : 0.0F);
    command.command(static_cast<std::uint8_t>(j % 4));
    command.source(svr_msgs::msg::DriveCommand_Constants::SOURCE_EXPERT);
    add(DriveTime(j), "/svr/drive/cmd", dds::EncodeCdr<svr_msgs::msg::DriveCommandPubSubType>(command));
  }
  for (int k = 0; k < 100; ++k) {
    nav_msgs::msg::Odometry wheel;
    wheel.twist().twist().linear().x(0.125 * k);
    add(OdomTime(k) + 1, "/svr/real/wheel_odom", dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(wheel));
    nav_msgs::msg::Odometry pose;
    pose.pose().pose().position().x(1.0 * k);
    pose.pose().pose().position().y(-2.0 * k);
    const double yaw = 0.01 * k;
    pose.pose().pose().orientation().z(std::sin(yaw / 2));
    pose.pose().pose().orientation().w(std::cos(yaw / 2));
    add(OdomTime(k) + 2, "/svr/coloc/virtual_odom", dds::EncodeCdr<nav_msgs::msg::OdometryPubSubType>(pose));
  }
  for (int m = 0; m < 15; ++m) {
    svr_msgs::msg::RouteCommand route;
    route.command(static_cast<std::uint8_t>(m < 5 ? 0 : 1));
    route.distance_to_junction(20.0 - m);
    add(kT0 + m * 100 * kMs + 3, "/svr/route/command", dds::EncodeCdr<svr_msgs::msg::RouteCommandPubSubType>(route));
    svr_msgs::msg::ScenarioState state;
    state.scenario("cut_in, \"fast\"");  // a comma and quotes: the CSV must quote it
    state.phase(svr_msgs::msg::ScenarioState_Constants::PHASE_RUNNING);
    state.scenario_time(0.1 * m);
    add(kT0 + m * 100 * kMs + 4, "/svr/virtual/scenario_state", dds::EncodeCdr<svr_msgs::msg::ScenarioStatePubSubType>(state));
  }
  svr_msgs::msg::CollisionEvent contact;
  contact.first("ego");
  contact.other("car_1");
  add(kT0 + 700 * kMs, "/svr/virtual/collisions", dds::EncodeCdr<svr_msgs::msg::CollisionEventPubSubType>(contact));
  if (spec.corrupt) {
    // Between the commands of 470 and 520 ms (image 6 at 500 ms must still get the 470 ms one),
    // and between the odometry of 440 and 460 ms.
    add(kT0 + 480 * kMs, "/svr/drive/cmd", {0x00, 0x01, 0x00, 0x00, 0x12});
    add(kT0 + 445 * kMs, "/svr/real/wheel_odom", {0x07, 0x07});
    // Image 5's bytes cut in half (the Image's data sequence says more bytes follow).
    std::get<2>(messages[5]).resize(std::get<2>(messages[5]).size() / 2);
  }
  if (spec.tie) {
    svr_msgs::msg::DriveCommand command;
    command.steer(0.75F);
    command.throttle(0.25F);
    command.source(svr_msgs::msg::DriveCommand_Constants::SOURCE_HUMAN);
    add(ImageTime(9), "/svr/drive/cmd", dds::EncodeCdr<svr_msgs::msg::DriveCommandPubSubType>(command));
  }
  // Receive-time order; at equal times the side message first (the tie case), as it was written.
  std::stable_sort(messages.begin(), messages.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    return std::get<1>(a) != kRealImage && std::get<1>(b) == kRealImage;
  });
  for (auto& [t, topic, bytes] : messages) EXPECT_TRUE(writer.Write(topic, t, std::move(bytes)));
  writer.Close();
  return config.directory;
}

/// index.csv as rows of fields (RFC 4180 quoting), header first.
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    rows.push_back(fields);
  }
  return rows;
}

/// Column @p name of @p row, looked up in the header.
std::string Field(const std::vector<std::vector<std::string>>& csv, std::size_t row, const std::string& name) {
  const auto& header = csv.at(0);
  const auto at = std::find(header.begin(), header.end(), name);
  EXPECT_NE(at, header.end()) << "no column " << name;
  return csv.at(row).at(static_cast<std::size_t>(at - header.begin()));
}

/// The latest index with time(index) <= t, or -1.
template <class TimeOf>
int LatestAtOrBefore(std::int64_t t, int count, TimeOf time_of) {
  int latest = -1;
  for (int n = 0; n < count && time_of(n) <= t; ++n) latest = n;
  return latest;
}

ExportOptions Options(const std::string& bag, const test::ScratchDir& dir) {
  ExportOptions options;
  options.bag = bag;
  options.output_dir = dir.Path("dataset");
  return options;
}

TEST(ExportDataset, WritesOnePngPerFrameWithTheRecordedPixels) {
  test::ScratchDir dir("export_pixels");
  const ExportOptions options = Options(MakeBag(dir), dir);
  const ExportStats stats = ExportDataset(options);
  // Image 0 (100 ms) precedes the first command (120 ms); images 15-19 (from 1100 ms) are
  // more than 0.2 s after the last one (870 ms): 20 - 1 - 5 = 14 frames, from image 1.
  ASSERT_EQ(stats.frames_written, 14U);
  std::size_t pngs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(options.output_dir + "/images")) {
    pngs += entry.path().extension() == ".png" ? 1 : 0;
  }
  EXPECT_EQ(pngs, 14U);
  for (int frame = 0; frame < 14; ++frame) {
    char name[32];
    std::snprintf(name, sizeof(name), "/images/%06d.png", frame);
    const cv::Mat bgr = cv::imread(options.output_dir + name, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(bgr.type(), CV_8UC3) << name;
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    const cv::Mat expected = Rgb(frame + 1, 0);
    EXPECT_EQ(cv::norm(rgb, expected, cv::NORM_INF), 0.0) << name << " differs from image " << frame + 1;
  }
}

TEST(ExportDataset, PairsEachFrameWithTheLatestCommandSpeedAndPoseNotAFutureOne) {
  test::ScratchDir dir("export_pairing");
  const ExportOptions options = Options(MakeBag(dir), dir);
  ExportDataset(options);
  const auto csv = ReadCsv(options.output_dir + "/index.csv");
  ASSERT_EQ(csv.size(), 15U);  // header + 14 frames
  EXPECT_EQ(csv[0], DatasetColumns());
  for (std::size_t row = 1; row < csv.size(); ++row) {
    const int image = static_cast<int>(row);  // frame 0 is image 1
    const std::int64_t t = ImageTime(image);
    SCOPED_TRACE("image " + std::to_string(image));
    EXPECT_EQ(Field(csv, row, "frame"), std::to_string(row - 1));
    EXPECT_EQ(Field(csv, row, "bag_time_ns"), std::to_string(t));
    EXPECT_EQ(Field(csv, row, "image_stamp_ns"), std::to_string(t - 10 * kMs));
    char file[32];
    std::snprintf(file, sizeof(file), "images/%06zu.png", row - 1);
    EXPECT_EQ(Field(csv, row, "image_file"), file);

    // Commands at 120 + 50 j ms; each image lies strictly between two, so using the next
    // (future) one would show as a steer 0.0625 too large.
    const int j = LatestAtOrBefore(t, kDriveCount, DriveTime);
    ASSERT_GE(j, 0);
    EXPECT_EQ(std::stof(Field(csv, row, "steer")), SteerOf(j));
    EXPECT_EQ(Field(csv, row, "throttle"), "0.25");
    EXPECT_EQ(Field(csv, row, "brake"), j == 3 ? "1" : "0");
    EXPECT_EQ(Field(csv, row, "command"), std::to_string(j % 4));
    const char* const names[] = {"FOLLOW_LANE", "LEFT", "RIGHT", "STRAIGHT"};
    EXPECT_EQ(Field(csv, row, "command_name"), names[j % 4]);
    EXPECT_EQ(Field(csv, row, "drive_source"), "2");
    EXPECT_EQ(Field(csv, row, "drive_source_name"), "EXPERT");
    EXPECT_NEAR(std::stod(Field(csv, row, "drive_age_s")), static_cast<double>(t - DriveTime(j)) * 1e-9, 1e-9);

    // Odometry k at 20 k ms, wheel + 1 ns, pose + 2 ns: image 3 (300 ms + 1 ns) gets the
    // wheel odometry of 300 ms + 1 ns (received at its very time) but the pose of 280 ms + 2 ns.
    const int k_wheel = LatestAtOrBefore(t, 100, [](int n) { return OdomTime(n) + 1; });
    const int k = LatestAtOrBefore(t, 100, [](int n) { return OdomTime(n) + 2; });
    EXPECT_DOUBLE_EQ(std::stod(Field(csv, row, "speed_mps")), 0.125 * k_wheel);
    EXPECT_DOUBLE_EQ(std::stod(Field(csv, row, "pose_x_m")), 1.0 * k);
    EXPECT_DOUBLE_EQ(std::stod(Field(csv, row, "pose_y_m")), -2.0 * k);
    EXPECT_NEAR(std::stod(Field(csv, row, "pose_yaw_rad")), 0.01 * k, 1e-9);  // %.9g of atan2 of float-free math
    EXPECT_LE(std::stod(Field(csv, row, "pose_age_s")), 0.020);

    const int m = LatestAtOrBefore(t, 15, [](int n) { return kT0 + n * 100 * kMs + 3; });
    EXPECT_EQ(Field(csv, row, "route_command"), m < 5 ? "0" : "1");
    EXPECT_DOUBLE_EQ(std::stod(Field(csv, row, "distance_to_junction_m")), 20.0 - m);
    EXPECT_EQ(Field(csv, row, "scenario"), "cut_in, \"fast\"");
    EXPECT_EQ(Field(csv, row, "scenario_phase"), "RUNNING");
    EXPECT_EQ(Field(csv, row, "scenario_outcome"), "PENDING");
    // The contact at 700 ms: image 9 (700.000003 ms) is the first after it.
    EXPECT_EQ(Field(csv, row, "collided"), t >= kT0 + 700 * kMs ? "1" : "0");
  }
}

TEST(ExportDataset, SkipsAndCountsFramesWithoutAFreshCommand) {
  test::ScratchDir dir("export_stale");
  ExportOptions options = Options(MakeBag(dir), dir);
  const ExportStats stats = ExportDataset(options);
  EXPECT_EQ(stats.images_in_range, 20U);
  EXPECT_EQ(stats.Skipped(SkipReason::kNoDriveCommand), 1U);     // image 0
  EXPECT_EQ(stats.Skipped(SkipReason::kStaleDriveCommand), 5U);  // images 15-19
  EXPECT_EQ(stats.SkippedTotal(), 6U);
  EXPECT_EQ(stats.topics.at("/svr/drive/cmd").messages, 16U);
  EXPECT_EQ(stats.topics.at(kRealImage).messages, 20U);
  EXPECT_EQ(stats.image_topic, kRealImage);

  // With 0.5 s, images up to 1370 ms pass: 870 ms + 500 ms = 1370 ms > image 19 (1366.7 ms).
  test::ScratchDir dir2("export_stale_long");
  options.output_dir = dir2.Path("dataset");
  options.max_age_s = 0.5;
  EXPECT_EQ(ExportDataset(options).frames_written, 19U);

  const YAML::Node summary = YAML::LoadFile(dir.Path("dataset") + "/dataset.yaml");
  EXPECT_EQ(summary["frames_written"].as<int>(), 14);
  EXPECT_EQ(summary["skipped"]["stale_drive_command"].as<int>(), 5);
  EXPECT_EQ(summary["skipped"]["no_drive_command"].as<int>(), 1);
  EXPECT_EQ(summary["options"]["image_topic"].as<std::string>(), kRealImage);
  EXPECT_EQ(summary["topics"]["/svr/drive/cmd"]["messages"].as<int>(), 16);
  EXPECT_FALSE(std::filesystem::exists(dir.Path("dataset") + "/index.csv.tmp"));
}

TEST(ExportDataset, ResizesToTheRequestedSize) {
  test::ScratchDir dir("export_resize");
  ExportOptions options = Options(MakeBag(dir), dir);
  options.resize_width = 4;
  options.resize_height = 3;
  ASSERT_EQ(ExportDataset(options).frames_written, 14U);
  const cv::Mat bgr = cv::imread(options.output_dir + "/images/000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.cols, 4);
  ASSERT_EQ(bgr.rows, 3);
  // A 2x2 area average of image 1: blue (RGB's third channel) is 199 everywhere; red averages
  // rows 2r and 2r+1 (10 + 2r + 0.5, rounded); green columns 2c and 2c+1 (40 c + 10).
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const cv::Vec3b px = bgr.at<cv::Vec3b>(r, c);
      EXPECT_EQ(px[0], 199);
      EXPECT_NEAR(px[2], 10 + 2 * r + 0.5, 0.5);
      EXPECT_EQ(px[1], 40 * c + 10);
    }
  }
}

TEST(ExportDataset, RefusesAnOutputFolderThatHoldsFiles) {
  test::ScratchDir dir("export_exists");
  ExportOptions options = Options(MakeBag(dir), dir);
  std::filesystem::create_directories(options.output_dir);
  std::ofstream(options.output_dir + "/keep.txt") << "precious";
  EXPECT_THAT([&] { ExportDataset(options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'" + options.output_dir +
                                                             "' already exists and is not empty; a dataset is never overwritten")));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(options.output_dir), std::filesystem::directory_iterator{}),
            1);  // untouched

  // An empty folder (e.g. made by a job scheduler) is fine.
  options.output_dir = dir.Path("empty");
  std::filesystem::create_directories(options.output_dir);
  EXPECT_EQ(ExportDataset(options).frames_written, 14U);
}

TEST(ExportDataset, CountsCorruptMessagesAndCarriesOn) {
  test::ScratchDir dir("export_corrupt");
  const ExportOptions options = Options(MakeBag(dir, {false, true, false}), dir);
  const ExportStats stats = ExportDataset(options);
  EXPECT_EQ(stats.topics.at(kRealImage).decode_failures, 1U);
  EXPECT_EQ(stats.topics.at("/svr/drive/cmd").decode_failures, 1U);
  EXPECT_EQ(stats.topics.at("/svr/real/wheel_odom").decode_failures, 1U);
  EXPECT_EQ(stats.topics.at("/svr/coloc/virtual_odom").decode_failures, 0U);
  EXPECT_EQ(stats.Skipped(SkipReason::kImageUndecodable), 1U);  // image 5
  EXPECT_EQ(stats.frames_written, 13U);
  // Image 6 (500 ms + 2 ns) still gets the last good command (470 ms), and the speed of 500 ms + 1 ns.
  const auto csv = ReadCsv(options.output_dir + "/index.csv");
  ASSERT_EQ(csv.size(), 14U);
  EXPECT_EQ(Field(csv, 5, "bag_time_ns"), std::to_string(ImageTime(6)));
  EXPECT_EQ(std::stof(Field(csv, 5, "steer")), SteerOf(7));
  EXPECT_DOUBLE_EQ(std::stod(Field(csv, 5, "speed_mps")), 0.125 * 25);
}

TEST(ExportDataset, UsesACommandReceivedAtTheImagesOwnTime) {
  test::ScratchDir dir("export_tie");
  const ExportOptions options = Options(MakeBag(dir, {false, false, true}), dir);
  ExportDataset(options);
  const auto csv = ReadCsv(options.output_dir + "/index.csv");
  EXPECT_EQ(Field(csv, 9, "bag_time_ns"), std::to_string(ImageTime(9)));
  EXPECT_EQ(Field(csv, 9, "steer"), "0.75");
  EXPECT_EQ(Field(csv, 9, "drive_source_name"), "HUMAN");
  EXPECT_EQ(Field(csv, 9, "drive_age_s"), "0");
}

TEST(ExportDataset, PrefersTheArImageAndHonoursAnExplicitTopic) {
  test::ScratchDir dir("export_topics");
  const std::string bag = MakeBag(dir, {true, false, false});
  ExportOptions options = Options(bag, dir);
  EXPECT_EQ(ExportDataset(options).image_topic, kArImage);
  cv::Mat bgr = cv::imread(options.output_dir + "/images/000000.png");
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0)[1], 1);  // green = 20 c + salt, salt 1 = AR

  options.output_dir = dir.Path("real");
  options.image_topic = kRealImage;
  EXPECT_EQ(ExportDataset(options).image_topic, kRealImage);
  bgr = cv::imread(options.output_dir + "/images/000000.png");
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0)[1], 0);

  options.output_dir = dir.Path("missing");
  options.image_topic = "/svr/virtual/camera/image";
  EXPECT_THAT([&] { ExportDataset(options); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("has no image topic /svr/virtual/camera/image (its image topics: "
                                                             "/svr/real/camera/image, /svr/ar/camera/image)")));
  options.image_topic = "/svr/drive/cmd";
  EXPECT_THAT([&] { ExportDataset(options); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("topic /svr/drive/cmd has type svr_msgs/msg/DriveCommand, not sensor_msgs/msg/Image")));
}

TEST(ExportDataset, ExportsOnlyTheTimeRangeButKeepsTheStateBeforeIt) {
  test::ScratchDir dir("export_range");
  ExportOptions options = Options(MakeBag(dir), dir);
  options.start_s = 0.5;  // from image 6 (100 ms + 6 x 66.666667 ms = 500 ms + 2 ns); image 5 is at 433 ms
  options.end_s = 0.8;    // up to image 10 (766.7 ms); image 11 is at 833.3 ms
  const ExportStats stats = ExportDataset(options);
  EXPECT_EQ(stats.images_in_range, 5U);
  EXPECT_EQ(stats.frames_written, 5U);
  const auto csv = ReadCsv(options.output_dir + "/index.csv");
  ASSERT_EQ(csv.size(), 6U);
  EXPECT_EQ(Field(csv, 1, "frame"), "0");
  EXPECT_EQ(Field(csv, 1, "bag_time_ns"), std::to_string(ImageTime(6)));
  EXPECT_EQ(std::stof(Field(csv, 1, "steer")), SteerOf(7));  // received before the range
}

TEST(ExportOptions, ValidateNamesTheFieldAndValue) {
  ExportOptions options;
  options.bag = "b";
  options.output_dir = "o";
  options.resize_width = 200;
  EXPECT_THAT([&] { options.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("ExportOptions.resize must be 0x0 (none) or both in 1..16384 px (got 200x0)")));
  options.resize_height = 88;
  EXPECT_NO_THROW(options.Validate());
  options.max_age_s = 0;
  EXPECT_THAT([&] { options.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("ExportOptions.max_age_s must be > 0 s (got 0)")));
  options.max_age_s = 0.2;
  options.start_s = 2;
  options.end_s = 1;
  EXPECT_THAT([&] { options.Validate(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("ExportOptions.end_s 1 s is not after start_s 2 s")));
}

}  // namespace
}  // namespace svr::dataset
