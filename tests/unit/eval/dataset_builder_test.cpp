// `svr dataset build`'s core (svr/eval/dataset_builder.h): every variant's folder in the
// dataset layout with the requested count, the three obstacle variants frame by frame from one
// drive (same labels, images that differ only by what is composited), the real variant without
// agents, enhanced SVR's extra frames, manifests, determinism for a seed, and refusals.

#include "svr/eval/dataset_builder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

namespace svr::eval {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("svr_dataset_builder_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// index.csv as rows of cells (no quoted cells in these datasets).
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::size_t Column(const std::vector<std::vector<std::string>>& csv, const std::string& name) {
  const auto& header = csv.at(0);
  return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

DatasetBuildConfig SmallCarFollowing(const std::string& dir) {
  DatasetBuildConfig config;
  config.output_dir = dir;
  config.scenarios = {Shipped("car_following.yaml")};
  config.samples = 41;
  config.enhanced_fraction = 0.049;  // 2 background-changed frames
  config.max_episode_s = 4.0;        // several episodes: 40 frames each at 10 Hz
  return config;
}

TEST(BuildDatasets, WritesEveryVariantFromOneDriveWithItsManifest) {
  const std::string dir = FreshDir("all");
  const DatasetBuildConfig config = SmallCarFollowing(dir);
  const DatasetBuildReport report = BuildDatasets(config);

  ASSERT_EQ(report.variants.size(), 5u);
  for (DatasetVariant v : kDatasetVariants) {
    SCOPED_TRACE(VariantName(v));
    const fs::path folder = fs::path(dir) / VariantName(v);
    const auto csv = ReadCsv((folder / "index.csv").string());
    const std::uint64_t expected = v == DatasetVariant::kEnhancedSvr ? 43 : 41;
    EXPECT_EQ(report.variants.at(v).frames, expected);
    ASSERT_EQ(csv.size(), expected + 1) << "header + one row per frame";
    for (std::size_t r = 1; r < csv.size(); ++r) {
      ASSERT_TRUE(fs::exists(folder / csv[r][Column(csv, "image_file")]));
    }
    const cv::Mat image = cv::imread((folder / "images/000000.png").string());
    EXPECT_EQ(image.cols, 320);
    EXPECT_EQ(image.rows, 240);
    const YAML::Node manifest = YAML::LoadFile((folder / "dataset.yaml").string());
    EXPECT_EQ(manifest["variant"].as<std::string>(), VariantName(v));
    EXPECT_EQ(manifest["frames"].as<std::uint64_t>(), expected);
    EXPECT_EQ(manifest["content_hash"].as<std::string>(), report.variants.at(v).content_hash);
    EXPECT_EQ(manifest["per_scenario"]["car_following"].as<std::uint64_t>(), expected);
    std::uint64_t commands = 0;
    for (const auto& c : manifest["per_command"]) commands += c.second.as<std::uint64_t>();
    EXPECT_EQ(commands, expected);
    EXPECT_GE(manifest["episodes"].size(), 2u) << "41 frames of 4 s drives take two episodes";
  }
  EXPECT_TRUE(fs::exists(fs::path(dir) / "manifest.yaml"));

  // The obstacle variants share their drives: identical labels row by row.
  const auto virtual_csv = ReadCsv(dir + "/virtual/index.csv");
  const auto none_csv = ReadCsv(dir + "/no_registration/index.csv");
  const auto svr_csv = ReadCsv(dir + "/svr/index.csv");
  const auto real_csv = ReadCsv(dir + "/real/index.csv");
  EXPECT_EQ(virtual_csv, none_csv);
  EXPECT_EQ(none_csv, svr_csv);
  EXPECT_NE(real_csv, svr_csv) << "the real variant drives without agents, its own episodes";
  const auto enhanced_csv = ReadCsv(dir + "/enhanced_svr/index.csv");
  for (std::size_t r = 1; r < svr_csv.size(); ++r) {
    EXPECT_EQ(std::vector<std::string>(enhanced_csv[r].begin() + 1, enhanced_csv[r].end()),
              std::vector<std::string>(svr_csv[r].begin() + 1, svr_csv[r].end()));
  }

  // No registration and SVR paste the lead car in some frames (different places), and in every
  // other frame show the same real image.
  int differing = 0;
  for (std::size_t r = 1; r < svr_csv.size(); ++r) {
    const std::string file = svr_csv[r][Column(svr_csv, "image_file")];
    const cv::Mat a = cv::imread(dir + "/svr/" + file), b = cv::imread(dir + "/no_registration/" + file);
    differing += cv::norm(a, b, cv::NORM_INF) > 0;
  }
  EXPECT_GT(differing, 0) << "the lead car is in view";
  // Labels are the expert's: actions in range, the drive source EXPERT.
  for (std::size_t r = 1; r < svr_csv.size(); ++r) {
    EXPECT_EQ(svr_csv[r][Column(svr_csv, "drive_source_name")], "EXPERT");
    const double steer = std::stod(svr_csv[r][Column(svr_csv, "steer")]);
    EXPECT_LE(std::abs(steer), 1.0);
  }
}

TEST(BuildDatasets, IsDeterministicForASeedAndDiffersForAnother) {
  DatasetBuildConfig config = SmallCarFollowing(FreshDir("seed_a"));
  config.samples = 12;
  config.variants = {DatasetVariant::kReal, DatasetVariant::kSvr};
  const DatasetBuildReport a = BuildDatasets(config);
  config.output_dir = FreshDir("seed_b");
  const DatasetBuildReport b = BuildDatasets(config);
  config.output_dir = FreshDir("seed_c");
  config.seed = 2;
  const DatasetBuildReport c = BuildDatasets(config);
  for (DatasetVariant v : {DatasetVariant::kReal, DatasetVariant::kSvr}) {
    EXPECT_EQ(a.variants.at(v).content_hash, b.variants.at(v).content_hash) << VariantName(v);
    EXPECT_NE(a.variants.at(v).content_hash, c.variants.at(v).content_hash) << VariantName(v);
  }
  EXPECT_FALSE(fs::exists(fs::path(config.output_dir) / "virtual")) << "only the variants asked for";
}

TEST(BuildDatasets, RefusesBadRequestsBeforeWritingAnything) {
  DatasetBuildConfig config = SmallCarFollowing(FreshDir("refusals"));
  const auto refuses = [&](const DatasetBuildConfig& c, const std::string& message) {
    EXPECT_THAT([&] { BuildDatasets(c); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr(message)));
    EXPECT_FALSE(fs::exists(c.output_dir)) << message;
  };
  DatasetBuildConfig bad = config;
  bad.enhanced_fraction = 0.05;
  refuses(bad, "DatasetBuildConfig.enhanced_fraction must be in [0, 0.05)");
  bad = config;
  bad.samples = 0;
  refuses(bad, "DatasetBuildConfig.samples must be in [1, 10000000] (got 0)");
  bad = config;
  bad.scenarios = {"/nonexistent/scenario.yaml"};
  refuses(bad, "no scenario file '/nonexistent/scenario.yaml'");
  bad = config;
  bad.variants = {DatasetVariant::kSvr, DatasetVariant::kSvr};
  refuses(bad, "variants must be listed once each");
  bad = config;
  bad.frame_rate_hz = std::nan("");
  refuses(bad, "frame_rate_hz must be in (0, 30] Hz");

  fs::create_directories(config.output_dir);
  std::ofstream(config.output_dir + "/keep.txt") << "precious";
  EXPECT_THAT([&] { BuildDatasets(config); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("already exists and is not empty")));
  EXPECT_EQ(std::distance(fs::directory_iterator(config.output_dir), fs::directory_iterator{}), 1);
}

}  // namespace
}  // namespace svr::eval
