// Grad-CAM of the CIL network (svr/cil/grad_cam.h): the layer grids against the network's
// activations, shape, type, range and determinism of the maps and the overlay, the errors,
// and that the map points at the evidence: a tiny network trained to brake exactly when a red
// square is in view puts the brake's Grad-CAM mass on that square, not on a blue distractor.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "cil_test_util.h"
#include "svr/cil/grad_cam.h"
#include "svr/cil/input.h"
#include "svr/cil/network.h"

namespace svr::cil {
namespace {

using test::OneThreadTest;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using GradCamTest = OneThreadTest;

/// The smallest network the trainer tests use: fast enough to train in the test.
NetworkConfig Tiny() {
  NetworkConfig config;
  config.width_multiplier = 0.0625;
  return config;
}

cv::Mat RandomCamera(std::uint64_t seed) {
  cv::Mat rgb(kCameraHeight, kCameraWidth, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(rgb, cv::RNG::UNIFORM, 0, 256);
  return rgb;
}

TEST_F(GradCamTest, ConvGridsAreTheNetworksActivationSizes) {
  torch::manual_seed(1);
  CilNetwork network(Tiny());
  network->eval();
  const LayerSizes sizes = LayerSizesOf(Tiny());
  const torch::Tensor image = torch::rand({1, 3, kInputHeight, kInputWidth});
  const torch::Tensor speed = torch::zeros({1, 1});
  for (int conv = 1; conv <= kConvCount; ++conv) {
    const CilActivationOutput out = network->forward_with_activation(image, speed, conv);
    const ConvGrid grid = ConvGridOf(conv);
    EXPECT_EQ(out.activation.sizes().vec(),
              (std::vector<std::int64_t>{1, sizes.conv_channels[static_cast<std::size_t>(conv - 1)], grid.height,
                                         grid.width}))
        << "conv " << conv;
    EXPECT_TRUE(out.activation.requires_grad());
  }
  // The header's table: conv 6 is 6 x 20, cell 0 centred on input pixel 22 (2 + 2 + 2x1 + 4x1
  // + 4x1 + 8x1: half of each kernel - 1 times the stride so far), fields 45 px; conv 8 the
  // network's 2 x 16, centred on 38, 77 px.
  const ConvGrid conv6 = ConvGridOf(6);
  EXPECT_EQ(conv6.height, 6);
  EXPECT_EQ(conv6.width, 20);
  EXPECT_EQ(conv6.stride, 8);
  EXPECT_DOUBLE_EQ(conv6.offset, 22.0);
  EXPECT_EQ(conv6.receptive_field, 45);
  const ConvGrid conv8 = ConvGridOf(8);
  EXPECT_EQ(conv8.height, sizes.conv_out_height);
  EXPECT_EQ(conv8.width, sizes.conv_out_width);
  EXPECT_DOUBLE_EQ(conv8.offset, 38.0);
  EXPECT_EQ(conv8.receptive_field, 77);
}

TEST_F(GradCamTest, ForwardWithActivationOutputsWhatForwardDoes) {
  torch::manual_seed(2);
  CilNetwork network(Tiny());
  network->eval();
  const torch::Tensor image = torch::rand({2, 3, kInputHeight, kInputWidth});
  const torch::Tensor speed = torch::rand({2, 1});
  const CilOutput plain = network->forward(image, speed);
  const CilActivationOutput with = network->forward_with_activation(image, speed, 6);
  EXPECT_TRUE(torch::equal(plain.actions, with.output.actions));
  EXPECT_TRUE(torch::equal(plain.speed, with.output.speed));
  EXPECT_THAT([&] { network->forward_with_activation(image, speed, 9); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("convolution 9 does not exist, expected 1..8")));
}

void ExpectValidMap(const cv::Mat& map, int rows, int cols, const std::string& what) {
  ASSERT_EQ(map.type(), CV_32FC1) << what;
  ASSERT_EQ(map.rows, rows) << what;
  ASSERT_EQ(map.cols, cols) << what;
  EXPECT_TRUE(cv::checkRange(map)) << what << ": not finite";
  double min = 0;
  double max = 0;
  cv::minMaxLoc(map, &min, &max);
  EXPECT_GE(min, 0.0) << what;
  // Normalised by its maximum: 1 at the peak, or all zeros.
  EXPECT_TRUE(max == 1.0 || max == 0.0) << what << ": max " << max;
}

TEST_F(GradCamTest, MapsAndOverlayHaveTheCameraSizeAndLieInZeroOne) {
  torch::manual_seed(3);
  CilNetwork network(Tiny());
  GradCam cam(network.ptr());
  const cv::Mat rgb = RandomCamera(3);
  int non_zero = 0;
  for (const GradCamTarget target : {GradCamTarget::kBrake, GradCamTarget::kThrottle, GradCamTarget::kSteer}) {
    for (int conv = 1; conv <= kConvCount; ++conv) {
      const std::string what = std::string(ToString(target)) + " conv " + std::to_string(conv);
      const GradCamResult result = cam.Compute(rgb, 0.3, Command::kLeft, {target, conv});
      ExpectValidMap(result.camera_map, kCameraHeight, kCameraWidth, what);
      ExpectValidMap(result.input_map, kInputHeight, kInputWidth, what);
      const ConvGrid grid = ConvGridOf(conv);
      EXPECT_EQ(result.layer_map.size(), cv::Size(grid.width, grid.height)) << what;
      EXPECT_GE(result.peak, 0.0) << what;
      EXPECT_TRUE(std::isfinite(result.target_value)) << what;
      // The network does not see the rows above and below the crop.
      EXPECT_EQ(cv::countNonZero(result.camera_map.rowRange(0, kCropTop)), 0) << what;
      EXPECT_EQ(cv::countNonZero(result.camera_map.rowRange(kCropTop + kCropHeight, kCameraHeight)), 0) << what;
      if (result.peak > 0) {
        ++non_zero;
      } else {
        EXPECT_EQ(cv::countNonZero(result.camera_map), 0) << what << ": peak 0 but a non-zero map";
      }
      const cv::Mat overlay = RenderOverlay(rgb, result.camera_map);
      EXPECT_EQ(overlay.type(), CV_8UC3) << what;
      EXPECT_EQ(overlay.size(), rgb.size()) << what;
    }
  }
  // A random network's maps are often all zeros (no positive evidence); some must not be, or
  // the normalisation above went untested.
  EXPECT_GT(non_zero, 0);
}

TEST_F(GradCamTest, IsDeterministicAndLeavesTheNetworksModeAlone) {
  torch::manual_seed(4);
  NetworkConfig config = Tiny();
  CilNetwork network(config);
  network->train();  // dropout on: Compute must still run in eval mode
  GradCam cam(network.ptr());
  const cv::Mat rgb = RandomCamera(4);
  const GradCamConfig steer{GradCamTarget::kSteer, 5};
  const GradCamResult first = cam.Compute(rgb, 0.5, Command::kFollowLane, steer);
  EXPECT_TRUE(network->is_training());
  const GradCamResult second = cam.Compute(rgb, 0.5, Command::kFollowLane, steer);
  EXPECT_EQ(cv::norm(first.camera_map, second.camera_map, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(first.layer_map, second.layer_map, cv::NORM_INF), 0.0);
  network->eval();
  const GradCamResult in_eval = cam.Compute(rgb, 0.5, Command::kFollowLane, steer);
  EXPECT_EQ(cv::norm(first.camera_map, in_eval.camera_map, cv::NORM_INF), 0.0);
  EXPECT_FALSE(network->is_training());
}

TEST_F(GradCamTest, RefusesBadInputsNamingThem) {
  torch::manual_seed(5);
  CilNetwork network(Tiny());
  GradCam cam(network.ptr());
  const cv::Mat small(88, 200, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THAT([&] { cam.Compute(small, 0, Command::kFollowLane); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected a 320 x 240 RGB image")));
  const cv::Mat rgb = RandomCamera(5);
  EXPECT_THAT([&] { cam.Compute(rgb, 0, Command::kFollowLane, {GradCamTarget::kBrake, 0}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("convolution 0 does not exist, expected 1..8")));
  EXPECT_THAT([&] { RenderOverlay(rgb, cv::Mat::zeros(240, 320, CV_8UC1)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("CV_32FC1 map of one size")));
  EXPECT_THAT([&] { RenderOverlay(rgb, cv::Mat::zeros(240, 320, CV_32FC1), 1.5); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("map weight 1.5")));
  EXPECT_THAT([] { GradCamTargetFromString("gas"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'gas' is not one of brake, throttle, steer")));
  EXPECT_EQ(GradCamTargetFromString("steer"), GradCamTarget::kSteer);
  EXPECT_THAT([] { GradCam(std::shared_ptr<CilNetworkImpl>()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("null")));
}

TEST(GradCamOverlay, BlendsJetOverTheImageInRgb) {
  const cv::Mat grey(kCameraHeight, kCameraWidth, CV_8UC3, cv::Scalar::all(100));
  cv::Mat map = cv::Mat::zeros(kCameraHeight, kCameraWidth, CV_32FC1);
  map.at<float>(10, 20) = 1.0F;
  const cv::Mat overlay = RenderOverlay(grey, map, 0.5);
  // JET: 0 is dark blue RGB (0, 0, 128), 1 dark red RGB (128, 0, 0); half of each + half grey.
  EXPECT_EQ(overlay.at<cv::Vec3b>(0, 0), cv::Vec3b(50, 50, 114));
  EXPECT_EQ(overlay.at<cv::Vec3b>(10, 20), cv::Vec3b(114, 50, 50));
}

// --- The map moves with the evidence -------------------------------------------------------

constexpr int kSquarePx = 32;  ///< camera pixels: 20 x 16 of the network input
/// The region counted as "on the square": the square dilated by this on every side, since a
/// conv-6 cell is 8 input pixels (13 x 16 camera pixels) wide and the map is interpolated.
constexpr int kDilationPx = 16;

struct Scene {
  cv::Mat rgb;
  cv::Rect red;   ///< the evidence: brake 1 exactly when present (empty when absent)
  cv::Rect blue;  ///< a distractor as bright and as large, always present
};

cv::Rect RandomSquare(std::mt19937_64& rng, const cv::Rect& avoid) {
  std::uniform_int_distribution<int> x(0, kCameraWidth - kSquarePx);
  std::uniform_int_distribution<int> y(kCropTop, kCropTop + kCropHeight - kSquarePx);
  while (true) {
    const cv::Rect square(x(rng), y(rng), kSquarePx, kSquarePx);
    if ((square & avoid).area() == 0) return square;
  }
}

/// A grey background of random level and vertical gradient (nothing to memorise: fresh scenes
/// every step teach the squares, not the backgrounds), a blue square, and a red one if
/// @p with_red.
Scene MakeScene(std::mt19937_64& rng, bool with_red) {
  Scene scene;
  scene.rgb = cv::Mat(kCameraHeight, kCameraWidth, CV_8UC3);
  const int level = std::uniform_int_distribution<int>(60, 160)(rng);
  const int slope = std::uniform_int_distribution<int>(-40, 40)(rng);
  for (int row = 0; row < kCameraHeight; ++row) scene.rgb.row(row).setTo(cv::Scalar::all(level + slope * row / kCameraHeight));
  scene.blue = RandomSquare(rng, cv::Rect());
  scene.rgb(scene.blue).setTo(cv::Scalar(40, 40, 255));
  if (with_red) {
    scene.red = RandomSquare(rng, scene.blue);
    scene.rgb(scene.red).setTo(cv::Scalar(255, 40, 40));
  }
  return scene;
}

/// Adam on the follow-lane branch's brake: 1 with the red square, 0 without; fresh scenes.
void TrainToBrakeForRed(CilNetwork& network, int steps, std::mt19937_64& rng) {
  constexpr int kBatch = 8;
  constexpr double kLearningRate = 2e-3;  // 10x the trainer's: 200 steps suffice
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(kLearningRate));
  network->train();
  for (int step = 0; step < steps; ++step) {
    std::vector<cv::Mat> inputs;
    std::vector<float> brakes;
    for (int b = 0; b < kBatch; ++b) {
      const bool with_red = b % 2 == 0;  // balanced: half of every batch brakes
      inputs.push_back(CropAndResize(MakeScene(rng, with_red).rgb));
      brakes.push_back(with_red ? 1.0F : 0.0F);
    }
    const CilOutput out = network->forward(ImageTensor(inputs), torch::zeros({kBatch, 1}));
    const torch::Tensor loss = torch::mse_loss(out.actions.select(1, BranchIndex(Command::kFollowLane)).select(1, kBrake),
                                               torch::tensor(brakes));
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  network->eval();
}

/// The map's mass in @p region (camera pixels) over the region's share of the crop: 1 for a
/// map spread evenly, 0 for one that misses it or is all zeros.
double Concentration(const cv::Mat& camera_map, const cv::Rect& square) {
  const cv::Rect crop(kCropLeft, kCropTop, kCropWidth, kCropHeight);
  const cv::Rect region =
      cv::Rect(square.x - kDilationPx, square.y - kDilationPx, square.width + 2 * kDilationPx,
               square.height + 2 * kDilationPx) & crop;
  const double total = cv::sum(camera_map)[0];
  if (total <= 0) return 0;
  const double share = static_cast<double>(region.area()) / crop.area();
  return cv::sum(camera_map(region))[0] / total / share;
}

struct Evidence {
  double red = 0;        ///< mean Concentration on the red square
  double blue = 0;       ///< on the distractor
  double brake_red = 0;  ///< mean brake with the red square
  double brake_none = 0; ///< mean brake without it
};

Evidence Measure(CilNetwork& network, int scenes, std::uint64_t seed) {
  GradCam cam(network.ptr());
  std::mt19937_64 rng(seed);
  Evidence evidence;
  for (int i = 0; i < scenes; ++i) {
    const Scene scene = MakeScene(rng, true);
    const GradCamResult result = cam.Compute(scene.rgb, 0.0, Command::kFollowLane);  // brake, conv 6
    evidence.red += Concentration(result.camera_map, scene.red) / scenes;
    evidence.blue += Concentration(result.camera_map, scene.blue) / scenes;
    evidence.brake_red += result.target_value / scenes;
    evidence.brake_none += cam.Compute(MakeScene(rng, false).rgb, 0.0, Command::kFollowLane).target_value / scenes;
  }
  return evidence;
}

TEST_F(GradCamTest, TheBrakesMapPointsAtWhatMakesItBrake) {
  constexpr int kSteps = 200;
  constexpr int kHeldOut = 8;
  // A map spread evenly scores 1; 2 is the bar. Seeds 1-9 of this setup all learned the task;
  // 8 of them scored 3.0-8.5 on the red square (0.6-1.2 on the blue one), seed 5 1.6 (its
  // network brakes on evidence spread over the image). Seed 7, this test's: 7.4 and 0.8.
  constexpr double kMinConcentration = 2.0;
  torch::manual_seed(7);
  std::mt19937_64 rng(7);
  NetworkConfig config = Tiny();
  // No dropout: a few hundred steps must suffice to learn the task.
  config.image_fc_dropout = config.speed_fc_dropout = config.join_fc_dropout = config.branch_fc1_dropout = 0.0;
  CilNetwork network(config);

  // The untrained network scores below the bar: the test can fail.
  const Evidence untrained = Measure(network, kHeldOut, 100);
  EXPECT_LT(untrained.red, kMinConcentration);

  TrainToBrakeForRed(network, kSteps, rng);
  const Evidence trained = Measure(network, kHeldOut, 100);
  ASSERT_GT(trained.brake_red, 0.8) << "the network did not learn to brake for the red square";
  ASSERT_LT(trained.brake_none, 0.2) << "the network did not learn to brake only for the red square";
  EXPECT_GT(trained.red, kMinConcentration);
  EXPECT_GT(trained.red, 2.0 * trained.blue) << "the map is not specific to the evidence";
  std::printf("concentration: untrained %.2f, trained red %.2f blue %.2f; brake %.3f with red, %.3f without\n",
              untrained.red, trained.red, trained.blue, trained.brake_red, trained.brake_none);
}

}  // namespace
}  // namespace svr::cil
