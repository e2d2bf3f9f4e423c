// `svr dataset build` as a user runs it: a tiny build writes the variants, their manifests and
// a preview; bad requests exit with code 2 and a message, writing nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "test_process.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
const std::string kScenario = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/car_following.yaml";

class CliDatasetBuild : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("svr_cli_dataset_build_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string Path(const std::string& name) const { return (root_ / name).string(); }

  fs::path root_;
};

TEST_F(CliDatasetBuild, BuildsTheRequestedVariantsWithProgressAndAPreview) {
  const std::string out = Path("datasets");
  const auto result = svr::testing::RunCommand(kSvr + " dataset build " + out + " --scenario " + kScenario +
                                               " --samples 8 --variants virtual,svr");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("svr dataset build: obstacles  episode   0 car_following"));
  EXPECT_THAT(result.output, HasSubstr("ETA"));
  EXPECT_TRUE(fs::exists(out + "/virtual/index.csv"));
  EXPECT_TRUE(fs::exists(out + "/svr/dataset.yaml"));
  EXPECT_FALSE(fs::exists(out + "/real"));
  const cv::Mat preview = cv::imread(out + "/preview.png");
  EXPECT_EQ(preview.cols, 2 * 320) << "a column per variant";
}

TEST_F(CliDatasetBuild, RefusesBadRequestsWithExitCode2) {
  const auto expect_refused = [&](const std::string& arguments, const std::string& message) {
    const auto result = svr::testing::RunCommand(kSvr + " dataset build " + arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments << "\n" << result.output;
    EXPECT_THAT(result.output, HasSubstr(message)) << arguments;
  };
  expect_refused(Path("a") + " --scenario " + kScenario + " --variants svr,holodeck", "unknown variant 'holodeck'");
  expect_refused(Path("b") + " --scenario " + kScenario + " --samples 0", "--samples");
  expect_refused(Path("c") + " --scenario /nonexistent.yaml", "/nonexistent.yaml");
  expect_refused(Path("d") + " --scenario " + kScenario + " --enhanced-fraction 0.2", "--enhanced-fraction");
  expect_refused("", "output is required");
  for (const char* name : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(Path(name))) << name;

  // A scenario file that is not a scenario: the loader's message, nothing written.
  std::ofstream(Path("broken.yaml")) << "name: [unclosed\n";
  expect_refused(Path("e") + " --scenario " + Path("broken.yaml"), "broken.yaml");
  EXPECT_FALSE(fs::exists(Path("e")));

  fs::create_directories(Path("full"));
  std::ofstream(Path("full") + "/keep.txt") << "precious";
  expect_refused(Path("full") + " --scenario " + kScenario, "already exists and is not empty");
}

}  // namespace
