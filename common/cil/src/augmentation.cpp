#include "svr/cil/augmentation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace svr::cil {

namespace {

constexpr double kMaxGain = 4.0;
constexpr double kMaxLevels = 255.0;
constexpr double kMaxNoiseSigma = 128.0;
constexpr double kMaxBlurSigmaPx = 5.0;
constexpr int kMaxRectangles = 64;

void RequireProbability(double p, const char* field) {
  if (!(p >= 0.0 && p <= 1.0)) {
    throw std::invalid_argument(std::string("AugmentationConfig: ") + field + " = " + std::to_string(p) +
                                " is not a probability in [0, 1]");
  }
}

void RequireRange(double value, double lo, double hi, const char* field) {
  if (!(value >= lo && value <= hi)) {
    throw std::invalid_argument(std::string("AugmentationConfig: ") + field + " = " + std::to_string(value) +
                                " is not in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

void RequireOrdered(double lo, double hi, const char* lo_field, const char* hi_field) {
  if (!(lo <= hi)) {
    throw std::invalid_argument(std::string("AugmentationConfig: ") + lo_field + " = " + std::to_string(lo) +
                                " exceeds " + hi_field + " = " + std::to_string(hi));
  }
}

double Uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

/// True with probability @p p; draws nothing for p = 0 or 1, so that switching a transform
/// fully off or on does not shift the draws of the others.
bool Chance(std::mt19937_64& rng, double p) {
  if (p <= 0.0) return false;
  if (p >= 1.0) return true;
  return Uniform(rng, 0.0, 1.0) < p;
}

}  // namespace

AugmentationConfig AugmentationConfig::FromConfig(const ConfigNode& node) {
  AugmentationConfig c;
  c.enabled = node.Get("enabled", c.enabled);
  if (const auto colour = node.OptionalChild("colour")) {
    c.colour_probability = colour->GetInRange<double>("probability", 0.0, 1.0, c.colour_probability);
    c.colour_min_gain = colour->GetInRange<double>("min_gain", 0.0, kMaxGain, c.colour_min_gain);
    c.colour_max_gain = colour->GetInRange<double>("max_gain", 0.0, kMaxGain, c.colour_max_gain);
  }
  if (const auto brightness = node.OptionalChild("brightness")) {
    c.brightness_probability = brightness->GetInRange<double>("probability", 0.0, 1.0, c.brightness_probability);
    c.brightness_max_delta = brightness->GetInRange<double>("max_delta", 0.0, kMaxLevels, c.brightness_max_delta);
  }
  if (const auto contrast = node.OptionalChild("contrast")) {
    c.contrast_probability = contrast->GetInRange<double>("probability", 0.0, 1.0, c.contrast_probability);
    c.contrast_min_factor = contrast->GetInRange<double>("min_factor", 0.0, kMaxGain, c.contrast_min_factor);
    c.contrast_max_factor = contrast->GetInRange<double>("max_factor", 0.0, kMaxGain, c.contrast_max_factor);
  }
  if (const auto blur = node.OptionalChild("blur")) {
    c.blur_probability = blur->GetInRange<double>("probability", 0.0, 1.0, c.blur_probability);
    c.blur_max_sigma_px = blur->GetInRange<double>("max_sigma_px", 0.0, kMaxBlurSigmaPx, c.blur_max_sigma_px);
  }
  if (const auto noise = node.OptionalChild("noise")) {
    c.noise_probability = noise->GetInRange<double>("probability", 0.0, 1.0, c.noise_probability);
    c.noise_max_sigma = noise->GetInRange<double>("max_sigma", 0.0, kMaxNoiseSigma, c.noise_max_sigma);
  }
  if (const auto dropout = node.OptionalChild("dropout")) {
    c.dropout_probability = dropout->GetInRange<double>("probability", 0.0, 1.0, c.dropout_probability);
    c.dropout_max_rectangles = dropout->GetInRange<int>("max_rectangles", 1, kMaxRectangles, c.dropout_max_rectangles);
    c.dropout_max_size = dropout->GetInRange<double>("max_size", 0.0, 1.0, c.dropout_max_size);
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& error) {
    throw node.Error("", error.what());
  }
  return c;
}

void AugmentationConfig::Validate() const {
  RequireProbability(colour_probability, "colour_probability");
  RequireProbability(brightness_probability, "brightness_probability");
  RequireProbability(contrast_probability, "contrast_probability");
  RequireProbability(blur_probability, "blur_probability");
  RequireProbability(noise_probability, "noise_probability");
  RequireProbability(dropout_probability, "dropout_probability");
  RequireRange(colour_min_gain, 0.0, kMaxGain, "colour_min_gain");
  RequireRange(colour_max_gain, 0.0, kMaxGain, "colour_max_gain");
  RequireOrdered(colour_min_gain, colour_max_gain, "colour_min_gain", "colour_max_gain");
  RequireRange(brightness_max_delta, 0.0, kMaxLevels, "brightness_max_delta");
  RequireRange(contrast_min_factor, 0.0, kMaxGain, "contrast_min_factor");
  RequireRange(contrast_max_factor, 0.0, kMaxGain, "contrast_max_factor");
  RequireOrdered(contrast_min_factor, contrast_max_factor, "contrast_min_factor", "contrast_max_factor");
  RequireRange(blur_max_sigma_px, 0.0, kMaxBlurSigmaPx, "blur_max_sigma_px");
  RequireRange(noise_max_sigma, 0.0, kMaxNoiseSigma, "noise_max_sigma");
  RequireRange(dropout_max_rectangles, 1, kMaxRectangles, "dropout_max_rectangles");
  if (!(dropout_max_size > 0.0 && dropout_max_size <= 1.0)) {
    throw std::invalid_argument("AugmentationConfig: dropout_max_size = " + std::to_string(dropout_max_size) +
                                " is not in (0, 1]");
  }
}

cv::Mat Augment(const cv::Mat& input, const AugmentationConfig& config, std::mt19937_64& rng) {
  if (input.empty() || input.type() != CV_8UC3) {
    throw std::invalid_argument("Augment: expected a CV_8UC3 image, got " + std::to_string(input.cols) + " x " +
                                std::to_string(input.rows) + " of type " + cv::typeToString(input.type()));
  }
  if (!config.enabled) return input.clone();
  cv::Mat image;
  input.convertTo(image, CV_32FC3);
  if (Chance(rng, config.colour_probability)) {
    cv::Scalar gains;
    for (int c = 0; c < 3; ++c) gains[c] = Uniform(rng, config.colour_min_gain, config.colour_max_gain);
    cv::multiply(image, gains, image);
  }
  if (Chance(rng, config.brightness_probability)) {
    image += cv::Scalar::all(Uniform(rng, -config.brightness_max_delta, config.brightness_max_delta));
  }
  if (Chance(rng, config.contrast_probability)) {
    const double factor = Uniform(rng, config.contrast_min_factor, config.contrast_max_factor);
    const cv::Scalar channel_means = cv::mean(image);
    const double mean = (channel_means[0] + channel_means[1] + channel_means[2]) / 3.0;
    image.convertTo(image, -1, factor, mean * (1.0 - factor));
  }
  if (Chance(rng, config.blur_probability)) {
    const double sigma = Uniform(rng, 0.0, config.blur_max_sigma_px);
    const int half = static_cast<int>(std::ceil(3.0 * sigma));
    if (half > 0) {
      cv::GaussianBlur(image, image, cv::Size(2 * half + 1, 2 * half + 1), sigma, sigma, cv::BORDER_REFLECT_101);
    }
  }
  if (Chance(rng, config.noise_probability)) {
    const double sigma = Uniform(rng, 0.0, config.noise_max_sigma);
    cv::RNG noise_rng(rng());  // seeded from ours: reproducible, and cv::theRNG() stays untouched
    cv::Mat noise(image.size(), CV_32FC3);
    noise_rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
    image += noise;
  }
  cv::Mat output;
  image.convertTo(output, CV_8UC3);  // rounds and saturates to 0..255
  if (Chance(rng, config.dropout_probability)) {
    const int count = std::uniform_int_distribution<int>(1, config.dropout_max_rectangles)(rng);
    for (int i = 0; i < count; ++i) {
      const int width = std::max(1, static_cast<int>(std::lround(Uniform(rng, 0.0, config.dropout_max_size) * output.cols)));
      const int height = std::max(1, static_cast<int>(std::lround(Uniform(rng, 0.0, config.dropout_max_size) * output.rows)));
      const int x = std::uniform_int_distribution<int>(0, output.cols - width)(rng);
      const int y = std::uniform_int_distribution<int>(0, output.rows - height)(rng);
      output(cv::Rect(x, y, width, height)).setTo(cv::Scalar::all(0));
    }
  }
  return output;
}

}  // namespace svr::cil
