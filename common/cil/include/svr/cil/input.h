#pragma once

// The network's input, made the same way for training and for inference: THE crop-and-resize
// from the robot's 320 x 240 RGB camera image to CIL's 200 x 88 x 3 input, and its conversion
// to float CHW in [0, 1]. No torch here (svr/cil/network.h has the tensor-side helper).
//
// The crop keeps rows [kCropTop, kCropTop + kCropHeight) = [40, 216) at full width, then
// resizes 320 x 176 -> 200 x 88 with cv::INTER_AREA (pixel-area averaging: no aliasing when
// shrinking). Why these rows, for the LIMO front camera of svr::sim::RobotCamera() (16 cm
// above the ground, pitched down 0.15 rad, fy = 228.5 px, cy = 119.5 px), whose horizon lies
// at row cy - fy tan(0.15) = 85:
//   - Row 40 is 0.185 rad above the horizon. Nothing the driver reacts to is higher at the
//     distances that matter: a traffic-light head (0.35 m, 0.19 m above the camera) stays in
//     view until 1.0 m, the roof of a LIMO ahead (0.25 m) until 0.5 m. The 40 rows above show
//     only ceiling, sky and building tops: CIL drops its sky rows the same way (CARLA's
//     800 x 600 image cropped to rows [115, 510)).
//   - Row 216 sees the ground 0.26 m ahead of the camera; the 24 rows below add only a strip
//     of road nearer than that, which the rows above show a frame later.
//   - 176 = 2 x 88 makes the vertical shrink an exact 2:1 average. The horizontal one is
//     1.6:1, so shapes are stretched 1.25x vertically, close to CIL's own 1.12x.
//
// Colour order is RGB throughout (sensor_msgs rgb8, what the camera publishes). An image read
// with cv::imread is BGR and must be converted with cv::cvtColor(..., cv::COLOR_BGR2RGB) first.

#include <vector>

#include <opencv2/core.hpp>

namespace svr::cil {

/// The camera image CropAndResize takes: 320 x 240, 3 channels, 8 bit, RGB.
inline constexpr int kCameraWidth = 320;
inline constexpr int kCameraHeight = 240;

/// The crop, in camera pixels (see the file comment for why).
inline constexpr int kCropLeft = 0;
inline constexpr int kCropTop = 40;
inline constexpr int kCropWidth = kCameraWidth;
inline constexpr int kCropHeight = 176;

/// The network input: 200 wide, 88 high, 3 channels (CIL's size).
inline constexpr int kInputWidth = 200;
inline constexpr int kInputHeight = 88;
inline constexpr int kInputChannels = 3;
/// Floats in one CHW input: 3 x 88 x 200.
inline constexpr int kInputFloatCount = kInputChannels * kInputHeight * kInputWidth;

/// The crop of @p rgb_camera resized to the network input: a new 88 x 200 CV_8UC3 RGB image.
/// @throws std::invalid_argument naming the size, channel count and depth received when
///   @p rgb_camera is not 320 x 240 CV_8UC3.
cv::Mat CropAndResize(const cv::Mat& rgb_camera);

/// Writes @p network_input (88 x 200 CV_8UC3, as CropAndResize returns) to @p chw as
/// kInputFloatCount floats, channel-major (all R, then all G, then all B; each row-major),
/// each value / 255, so in [0, 1].
/// @throws std::invalid_argument naming the size, channels and depth when not 88 x 200 CV_8UC3.
void ToChwUnitFloat(const cv::Mat& network_input, float* chw);

/// ToChwUnitFloat into a new vector of kInputFloatCount floats.
std::vector<float> ToChwUnitFloat(const cv::Mat& network_input);

}  // namespace svr::cil
