// `svr world render` and `svr world scenario` as a user runs them: files appear, have the
// requested size, and the physical world's view differs from the twin's.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_process.h"

namespace {

using ::testing::HasSubstr;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
const std::string kWorlds = std::string(SVR_SOURCE_DIR) + "/deploy/worlds/";

std::pair<int, std::string> RunCommand(const std::string& command) {
  const svr::testing::CommandResult result = svr::testing::RunCommand(command);
  return {result.exit_code, result.output};
}

TEST(WorldRenderCommand, WritesBothWorldsViewsAndAMap) {
  const std::string out = ::testing::TempDir() + "/svr_world_render";
  std::filesystem::remove_all(out);
  const auto [code, output] = RunCommand(kSvr + " world render " + kWorlds + "mocam_city.yaml --physical " + kWorlds +
                                         "mocam_city.physical.yaml --x -5.5 --y -0.2 --width 160 --height 120 --out " + out);
  ASSERT_EQ(code, 0) << output;
  for (const char* suffix : {"virtual_rgb", "virtual_depth", "virtual_instances", "physical_rgb", "physical_depth",
                             "physical_instances"}) {
    const cv::Mat image = cv::imread(out + "/mocam_city_" + suffix + ".png");
    ASSERT_FALSE(image.empty()) << suffix;
    EXPECT_EQ(image.cols, 160) << suffix;
    EXPECT_EQ(image.rows, 120) << suffix;
  }
  const cv::Mat twin = cv::imread(out + "/mocam_city_virtual_rgb.png");
  const cv::Mat physical = cv::imread(out + "/mocam_city_physical_rgb.png");
  EXPECT_GT(cv::norm(twin, physical, cv::NORM_L1) / twin.total(), 5.0) << "the physical world looks like the twin";
  EXPECT_FALSE(cv::imread(out + "/mocam_city_top_down.png").empty());
}

TEST(WorldRenderCommand, RejectsABrokenWorldFileNamingIt) {
  const std::string path = ::testing::TempDir() + "/broken_world.yaml";
  std::FILE* file = std::fopen(path.c_str(), "w");
  std::fputs("name: broken\nroads:\n  - {id: r, points: [0, 0, 5, 0], lane_width_m: -1}\n", file);
  std::fclose(file);
  const auto [code, output] = RunCommand(kSvr + " world render " + path + " --out " + ::testing::TempDir());
  EXPECT_NE(code, 0);
  EXPECT_THAT(output, HasSubstr(path));
  EXPECT_THAT(output, HasSubstr("roads[0].lane_width_m"));
}

// The scenario is driven by the expert in the loop harness: it meets the cutter without a
// collision, every frame and the strip are written.
TEST(WorldScenarioCommand, TheExpertDrivesTheCutInWithoutCollisionAndFramesAppear) {
  const std::string out = ::testing::TempDir() + "/svr_world_scenario";
  std::filesystem::remove_all(out);
  const auto [code, output] = RunCommand(kSvr + " world scenario " + std::string(SVR_SOURCE_DIR) +
                                         "/deploy/scenarios/cut_in.yaml --frame-period 5 --strip-frames 3 --no-camera --out " +
                                         out);
  ASSERT_EQ(code, 0) << output;
  EXPECT_THAT(output, HasSubstr("driven by the expert"));
  EXPECT_THAT(output, HasSubstr("collisions: 0"));
  EXPECT_THAT(output, HasSubstr("expert: "));
  EXPECT_FALSE(cv::imread(out + "/frame_000_top_down.png").empty());
  EXPECT_FALSE(cv::imread(out + "/cut_in_strip.png").empty());
}

TEST(WorldScenarioCommand, AMissingScenarioIsNamed) {
  const auto [code, output] = RunCommand(kSvr + " world scenario /nonexistent/scenario.yaml --out " + ::testing::TempDir());
  EXPECT_NE(code, 0);
  EXPECT_THAT(output, HasSubstr("/nonexistent/scenario.yaml"));
}

}  // namespace
