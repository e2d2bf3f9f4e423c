#pragma once

// Image augmentation for training, on the network input (88 x 200 RGB, CropAndResize's
// output), after Codevilla et al. 2018 (Sec. IV-C: "change in contrast, brightness, and
// tone ... Gaussian blur, Gaussian noise, salt-and-pepper noise, and region dropout (masking
// out a random set of rectangles in the image, each rectangle taking roughly 1% of image
// area)"). Salt-and-pepper noise is left out: the camera's noise is Gaussian-like. Training
// only; validation and inference see the images as recorded. No torch here (OpenCV).
//
// Each transform is applied with its own probability (0 turns it off), in this order, to the
// image in float 0..255, then rounded and saturated back to 8 bit:
//   colour      each channel x its own gain ~ U[min_gain, max_gain]          (tone)
//   brightness  + delta ~ U[-max_delta, max_delta] on all channels
//   contrast    (x - mean) x factor + mean, factor ~ U[min_factor, max_factor], mean over
//               all pixels and channels
//   blur        Gaussian, sigma ~ U[0, max_sigma_px], kernel 2 ceil(3 sigma) + 1
//   noise       + N(0, sigma^2) per pixel and channel, sigma ~ U[0, max_sigma]
//   dropout     1..max_rectangles rectangles set to 0 (black), each side ~
//               U[0, max_size] x the image's side (at least 1 px), at a uniform position
//
// YAML (training.augmentation; every key optional):
//   enabled: true
//   colour:     {probability: 0.5, min_gain: 0.85, max_gain: 1.15}
//   brightness: {probability: 0.5, max_delta: 20}
//   contrast:   {probability: 0.5, min_factor: 0.7, max_factor: 1.3}
//   blur:       {probability: 0.2, max_sigma_px: 1.3}
//   noise:      {probability: 0.2, max_sigma: 8}
//   dropout:    {probability: 0.2, max_rectangles: 4, max_size: 0.2}

#include <random>

#include <opencv2/core.hpp>

#include "svr/base/config.h"

namespace svr::cil {

struct AugmentationConfig {
  bool enabled = true;  ///< false: Augment copies the image and draws nothing
  double colour_probability = 0.5;
  double colour_min_gain = 0.85;  ///< (0, 4]
  double colour_max_gain = 1.15;  ///< >= min_gain
  double brightness_probability = 0.5;
  double brightness_max_delta = 20.0;  ///< 8-bit levels, [0, 255]
  double contrast_probability = 0.5;
  double contrast_min_factor = 0.7;  ///< [0, 4]
  double contrast_max_factor = 1.3;  ///< >= min_factor
  double blur_probability = 0.2;
  /// px of the 200 x 88 input; 1.3 blurs about as much as the 1.6:1 resize does not. (0, 5]
  double blur_max_sigma_px = 1.3;
  double noise_probability = 0.2;
  double noise_max_sigma = 8.0;  ///< 8-bit levels, [0, 128]
  double dropout_probability = 0.2;
  int dropout_max_rectangles = 4;  ///< [1, 64]
  /// Fraction of the image's width and height per rectangle side; 0.2 x 0.2 at most is 4 %
  /// of the area, the mean of U[0, 0.2]^2 about 1 %, the paper's size. (0, 1]
  double dropout_max_size = 0.2;

  /// Reads @p node's keys (see the file comment); absent keys keep the defaults above.
  /// Unknown keys are left for the caller's RejectUnknownKeys on the root.
  /// @throws svr::ConfigError naming file, key and line for a wrong type or range, or for
  ///   limits Validate() refuses (a minimum above its maximum).
  static AugmentationConfig FromConfig(const ConfigNode& node);

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

/// @p input (CV_8UC3) with the transforms of the file comment drawn from @p rng, as a new
/// image of the same size and type. With config.enabled false a copy, and @p rng is not
/// advanced. The result depends only on @p input, @p config and the state of @p rng (which
/// it advances), so a seeded run is reproducible. @p config must be valid.
/// @throws std::invalid_argument naming the type when @p input is not CV_8UC3 or is empty.
cv::Mat Augment(const cv::Mat& input, const AugmentationConfig& config, std::mt19937_64& rng);

}  // namespace svr::cil
