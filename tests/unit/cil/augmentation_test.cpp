// svr_cil augmentation: off is the identity, each transform on its own changes pixels and
// keeps the 88 x 200 CV_8UC3 shape, seeded draws repeat, the config reads and checks its keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "svr/cil/augmentation.h"
#include "svr/cil/input.h"
#include "training_test_util.h"

namespace svr::cil {
namespace {

using ::testing::HasSubstr;

cv::Mat Input(int frame = 3) {
  cv::Mat rgb;
  cv::cvtColor(test::TinyImage(frame), rgb, cv::COLOR_BGR2RGB);
  return CropAndResize(rgb);
}

AugmentationConfig AllOff() {
  AugmentationConfig c;
  c.colour_probability = c.brightness_probability = c.contrast_probability = 0;
  c.blur_probability = c.noise_probability = c.dropout_probability = 0;
  return c;
}

double MaxDifference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

TEST(AugmentationTest, DisabledIsACopyAndDrawsNothing) {
  AugmentationConfig config;  // every transform at its default probability
  config.enabled = false;
  std::mt19937_64 rng(5);
  const cv::Mat input = Input();
  const cv::Mat output = Augment(input, config, rng);
  EXPECT_EQ(MaxDifference(output, input), 0.0);
  EXPECT_NE(output.data, input.data);  // a copy: augmenting never writes into the dataset
  EXPECT_EQ(rng, std::mt19937_64(5));
}

TEST(AugmentationTest, EveryProbabilityZeroIsTheIdentity) {
  std::mt19937_64 rng(5);
  const cv::Mat input = Input();
  EXPECT_EQ(MaxDifference(Augment(input, AllOff(), rng), input), 0.0);
}

/// Each transform alone, with probability 1: changes pixels over a few draws and keeps shape
/// and type. (Over 8 draws: a single draw of a small blur sigma or brightness delta may round
/// to no change.)
class EachTransformTest : public ::testing::TestWithParam<const char*> {};

TEST_P(EachTransformTest, ChangesPixelsAndKeepsShapeAndType) {
  AugmentationConfig config = AllOff();
  const std::string name = GetParam();
  if (name == "colour") config.colour_probability = 1;
  if (name == "brightness") config.brightness_probability = 1;
  if (name == "contrast") config.contrast_probability = 1;
  if (name == "blur") config.blur_probability = 1;
  if (name == "noise") config.noise_probability = 1;
  if (name == "dropout") config.dropout_probability = 1;
  std::mt19937_64 rng(11);
  const cv::Mat input = Input();
  double largest = 0;
  for (int draw = 0; draw < 8; ++draw) {
    const cv::Mat output = Augment(input, config, rng);
    ASSERT_EQ(output.type(), CV_8UC3);
    ASSERT_EQ(output.size(), cv::Size(kInputWidth, kInputHeight));
    largest = std::max(largest, MaxDifference(output, input));
  }
  EXPECT_GT(largest, 0.0) << name;
}

INSTANTIATE_TEST_SUITE_P(Transforms, EachTransformTest,
                         ::testing::Values("colour", "brightness", "contrast", "blur", "noise", "dropout"));

TEST(AugmentationTest, DropoutBlackensRectangles) {
  AugmentationConfig config = AllOff();
  config.dropout_probability = 1;
  std::mt19937_64 rng(2);
  const cv::Mat input = Input() + cv::Scalar::all(1);  // no black pixel before
  const cv::Mat output = Augment(input, config, rng);
  cv::Mat grey;
  cv::cvtColor(output, grey, cv::COLOR_RGB2GRAY);
  EXPECT_GT(input.total() - static_cast<std::size_t>(cv::countNonZero(grey)), 0U);
  // Outside the black pixels nothing changed.
  cv::Mat changed;
  cv::compare(output, input, changed, cv::CMP_NE);
  cv::Mat black;
  cv::compare(grey, 0, black, cv::CMP_EQ);
  cv::Mat changed_any;
  cv::cvtColor(changed, changed_any, cv::COLOR_RGB2GRAY);
  cv::Mat changed_not_black = (changed_any != 0) & (black == 0);
  EXPECT_EQ(cv::countNonZero(changed_not_black), 0);
}

TEST(AugmentationTest, TheSameSeedGivesTheSameImage) {
  AugmentationConfig config;
  config.colour_probability = config.brightness_probability = config.contrast_probability = 1;
  config.blur_probability = config.noise_probability = config.dropout_probability = 1;
  std::mt19937_64 a(7);
  std::mt19937_64 b(7);
  std::mt19937_64 c(8);
  const cv::Mat input = Input();
  const cv::Mat first = Augment(input, config, a);
  EXPECT_EQ(MaxDifference(first, Augment(input, config, b)), 0.0);
  EXPECT_GT(MaxDifference(first, Augment(input, config, c)), 0.0);
}

TEST(AugmentationTest, RefusesAnImageOfAnotherType) {
  std::mt19937_64 rng(1);
  EXPECT_THROW(Augment(cv::Mat(88, 200, CV_8UC1), AugmentationConfig{}, rng), std::invalid_argument);
}

TEST(AugmentationConfigTest, ReadsEverySection) {
  const ConfigNode node = ConfigNode::FromString(
      "enabled: true\n"
      "colour: {probability: 0.1, min_gain: 0.9, max_gain: 1.1}\n"
      "brightness: {probability: 0.2, max_delta: 10}\n"
      "contrast: {probability: 0.3, min_factor: 0.8, max_factor: 1.2}\n"
      "blur: {probability: 0.4, max_sigma_px: 1.0}\n"
      "noise: {probability: 0.5, max_sigma: 4}\n"
      "dropout: {probability: 0.6, max_rectangles: 2, max_size: 0.1}\n",
      "aug.yaml");
  const AugmentationConfig c = AugmentationConfig::FromConfig(node);
  node.RejectUnknownKeys();
  EXPECT_DOUBLE_EQ(c.colour_max_gain, 1.1);
  EXPECT_DOUBLE_EQ(c.brightness_max_delta, 10);
  EXPECT_DOUBLE_EQ(c.contrast_min_factor, 0.8);
  EXPECT_DOUBLE_EQ(c.blur_max_sigma_px, 1.0);
  EXPECT_DOUBLE_EQ(c.noise_probability, 0.5);
  EXPECT_EQ(c.dropout_max_rectangles, 2);
  EXPECT_DOUBLE_EQ(c.dropout_max_size, 0.1);
}

TEST(AugmentationConfigTest, RefusesAMinimumAboveItsMaximum) {
  const ConfigNode node = ConfigNode::FromString("contrast: {min_factor: 1.5, max_factor: 1.2}\n", "aug.yaml");
  try {
    AugmentationConfig::FromConfig(node);
    FAIL() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.what(), HasSubstr("contrast_min_factor = 1.5"));
    EXPECT_THAT(error.what(), HasSubstr("aug.yaml"));
  }
}

TEST(AugmentationConfigTest, RefusesAProbabilityAboveOne) {
  const ConfigNode node = ConfigNode::FromString("noise: {probability: 1.5}\n", "aug.yaml");
  EXPECT_THROW(AugmentationConfig::FromConfig(node), ConfigError);
}

}  // namespace
}  // namespace svr::cil
