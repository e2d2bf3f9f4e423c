// `svr cil grad-cam` as a user runs it: a saved tiny network and a PNG in, the overlay PNG out
// with the image's colours in the right order, and exit 2 with a message for each bad request.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <torch/torch.h>

#include "scratch_dir.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "test_process.h"

namespace {

using ::testing::HasSubstr;
using svr::testing::RunCommand;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";

class CliGradCam : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::set_num_threads(1);
    torch::manual_seed(1);
    svr::cil::NetworkConfig config;
    config.width_multiplier = 0.0625;
    svr::cil::CilNetwork network(config);
    svr::cil::SaveModel(network, Path("model.pt"));
    // Red (BGR on disk) with a white square in the crop.
    cv::Mat red(240, 320, CV_8UC3, cv::Scalar(0, 0, 200));
    red(cv::Rect(100, 100, 40, 40)).setTo(cv::Scalar::all(255));
    cv::imwrite(Path("red.png"), red);
    cv::imwrite(Path("small.png"), cv::Mat(88, 200, CV_8UC3, cv::Scalar::all(0)));
  }

  svr::testing::CommandResult Svr(const std::string& arguments) {
    return RunCommand(kSvr + " cil grad-cam " + arguments);
  }
  std::string Path(const std::string& name) const { return scratch_.Path(name); }
  std::string Inputs() const { return "--model " + Path("model.pt") + " --image " + Path("red.png"); }

  svr::testing::ScratchDir scratch_{"svr_cli_grad_cam_", "t"};
};

TEST_F(CliGradCam, WritesTheOverlayInTheImagesColours) {
  const auto result = Svr(Inputs() + " --speed 0.4 --command left --target steer --layer 5 --out " + Path("o.png"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("left steer"));
  EXPECT_THAT(result.output, HasSubstr("conv 5"));
  const cv::Mat overlay = cv::imread(Path("o.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(overlay.type(), CV_8UC3);
  ASSERT_EQ(overlay.size(), cv::Size(320, 240));
  // Row 0 is above the crop: map 0, JET's dark blue RGB (0, 0, 128) at 0.45 over RGB (200, 0, 0):
  // RGB (110, 0, 58), BGR (58, 0, 110) on disk. An image left BGR would come out BGR (168, 0, 0).
  EXPECT_EQ(overlay.at<cv::Vec3b>(0, 0), cv::Vec3b(58, 0, 110));

  const auto defaults = Svr(Inputs() + " --out " + Path("d.png"));
  ASSERT_EQ(defaults.exit_code, 0) << defaults.output;
  EXPECT_THAT(defaults.output, HasSubstr("follow brake"));
  EXPECT_THAT(defaults.output, HasSubstr("conv 6"));
  EXPECT_TRUE(std::filesystem::exists(Path("d.png")));
}

TEST_F(CliGradCam, BadUsageExitsTwoWithAMessage) {
  const auto no_model = Svr("--model " + Path("none.pt") + " --image " + Path("red.png") + " --out " + Path("o.png"));
  EXPECT_EQ(no_model.exit_code, 2) << no_model.output;
  EXPECT_THAT(no_model.output, HasSubstr("none.pt"));
  const auto small = Svr("--model " + Path("model.pt") + " --image " + Path("small.png") + " --out " + Path("o.png"));
  EXPECT_EQ(small.exit_code, 2) << small.output;
  EXPECT_THAT(small.output, HasSubstr("is 200 x 88, expected the camera's 320 x 240"));
  const auto no_image = Svr("--model " + Path("model.pt") + " --image " + Path("none.png") + " --out " + Path("o.png"));
  EXPECT_EQ(no_image.exit_code, 2) << no_image.output;
  EXPECT_THAT(no_image.output, HasSubstr("missing or does not decode"));
  const auto command = Svr(Inputs() + " --command up --out " + Path("o.png"));
  EXPECT_EQ(command.exit_code, 2) << command.output;
  EXPECT_THAT(command.output, HasSubstr("up"));
  const auto target = Svr(Inputs() + " --target gas --out " + Path("o.png"));
  EXPECT_EQ(target.exit_code, 2) << target.output;
  EXPECT_THAT(target.output, HasSubstr("gas"));
  const auto layer = Svr(Inputs() + " --layer 9 --out " + Path("o.png"));
  EXPECT_EQ(layer.exit_code, 2) << layer.output;
  const auto no_out = Svr(Inputs());
  EXPECT_EQ(no_out.exit_code, 2) << no_out.output;
  EXPECT_THAT(no_out.output, HasSubstr("--out"));
  EXPECT_FALSE(std::filesystem::exists(Path("o.png")));
  // Not a usage error: the output cannot be written.
  const auto unwritable = Svr(Inputs() + " --out " + Path("no/such/folder/o.png"));
  EXPECT_EQ(unwritable.exit_code, 1) << unwritable.output;
  EXPECT_THAT(unwritable.output, HasSubstr("cannot write"));
}

}  // namespace
