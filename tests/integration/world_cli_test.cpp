// `svr world render` and `svr world scenario` as a user runs them: files appear, have the
// requested size, and the physical world's view differs from the twin's.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <set>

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

// The agents are drawn where the base looks: the picture differs from the plain twin view,
// and both agents' instance colours (two ids) appear in the instance image beyond the twin's.
TEST(WorldRenderCommand, AgentsOptionDrawsAVehicleAndAPedestrianAheadOfTheBase) {
  const std::string out = ::testing::TempDir() + "/svr_world_render_agents";
  std::filesystem::remove_all(out);
  const auto [code, output] = RunCommand(kSvr + " world render " + kWorlds + "mocam_city.yaml --x -5.0 --y -0.675 " +
                                         "--width 160 --height 120 --agents --vehicle-livery taxi --out " + out);
  ASSERT_EQ(code, 0) << output;
  EXPECT_THAT(output, HasSubstr("twin with agents camera frame 160x120: "));
  const cv::Mat twin = cv::imread(out + "/mocam_city_virtual_rgb.png");
  const cv::Mat agents = cv::imread(out + "/mocam_city_agents_rgb.png");
  ASSERT_FALSE(agents.empty());
  EXPECT_EQ(agents.size(), twin.size());
  EXPECT_GT(cv::norm(twin, agents, cv::NORM_L1) / twin.total(), 5.0) << "no agent in view";
  const auto colours = [](const cv::Mat& image) {
    std::set<std::array<int, 3>> set;
    for (int v = 0; v < image.rows; ++v) {
      for (int u = 0; u < image.cols; ++u) {
        const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
        set.insert({c[0], c[1], c[2]});
      }
    }
    return set;
  };
  const auto twin_ids = colours(cv::imread(out + "/mocam_city_virtual_instances.png"));
  int new_ids = 0;
  for (const auto& c : colours(cv::imread(out + "/mocam_city_agents_instances.png"))) new_ids += twin_ids.count(c) == 0 ? 1 : 0;
  EXPECT_EQ(new_ids, 2);
}

TEST(WorldRenderCommand, RejectsAnUnknownLiveryListingItsKindsLiveries) {
  const auto [code, output] = RunCommand(kSvr + " world render " + kWorlds + "mocam_city.yaml --width 32 --height 24 " +
                                         "--agents --pedestrian-livery taxi --out " + ::testing::TempDir());
  EXPECT_NE(code, 0);
  EXPECT_THAT(output, HasSubstr("no pedestrian livery 'taxi'; pedestrian liveries: hi_vis, red_coat,"));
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
