#include "svr/cil/input.h"

#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace svr::cil {

namespace {

constexpr float kByteToUnit = 1.0F / 255.0F;

std::string Describe(const cv::Mat& image) {
  return std::to_string(image.cols) + " x " + std::to_string(image.rows) + " with " +
         std::to_string(image.channels()) + " channel(s) of depth " + cv::typeToString(image.depth());
}

void RequireRgb8(const cv::Mat& image, int width, int height, const char* function) {
  if (image.cols == width && image.rows == height && image.type() == CV_8UC3) return;
  throw std::invalid_argument(std::string(function) + ": expected a " + std::to_string(width) + " x " +
                              std::to_string(height) + " RGB image (CV_8UC3), got " + Describe(image));
}

}  // namespace

cv::Mat CropAndResize(const cv::Mat& rgb_camera) {
  RequireRgb8(rgb_camera, kCameraWidth, kCameraHeight, "CropAndResize");
  const cv::Mat crop = rgb_camera(cv::Rect(kCropLeft, kCropTop, kCropWidth, kCropHeight));
  cv::Mat network_input;
  cv::resize(crop, network_input, cv::Size(kInputWidth, kInputHeight), 0, 0, cv::INTER_AREA);
  return network_input;
}

void ToChwUnitFloat(const cv::Mat& network_input, float* chw) {
  RequireRgb8(network_input, kInputWidth, kInputHeight, "ToChwUnitFloat");
  constexpr int kPlane = kInputHeight * kInputWidth;
  for (int row = 0; row < kInputHeight; ++row) {
    const auto* pixel = network_input.ptr<cv::Vec3b>(row);
    for (int col = 0; col < kInputWidth; ++col) {
      const int offset = row * kInputWidth + col;
      for (int channel = 0; channel < kInputChannels; ++channel) {
        chw[channel * kPlane + offset] = static_cast<float>(pixel[col][channel]) * kByteToUnit;
      }
    }
  }
}

std::vector<float> ToChwUnitFloat(const cv::Mat& network_input) {
  std::vector<float> chw(kInputFloatCount);
  ToChwUnitFloat(network_input, chw.data());
  return chw;
}

}  // namespace svr::cil
