#pragma once

#include <string>

#include <opencv2/core/mat.hpp>

#include "sensor_msgs/msg/Image.h"
#include "std_msgs/msg/Header.h"

namespace svr::msgs {

/// The OpenCV type of a sensor_msgs Image encoding. Supported encodings:
///   rgb8, bgr8 -> CV_8UC3    rgba8, bgra8 -> CV_8UC4    mono8, 8UC1 -> CV_8UC1
///   8UC3 -> CV_8UC3          8UC4 -> CV_8UC4            mono16, 16UC1 -> CV_16UC1
///   32FC1 -> CV_32FC1
/// @throws ConversionError for any other encoding.
int CvTypeForEncoding(const std::string& encoding);

/// An owning, continuous deep copy of `image`'s pixels in host byte order.
/// Channels keep the encoding's order: an rgb8 image gives an RGB cv::Mat (no colour
/// conversion). Row padding (step > width * bytes per pixel) is dropped. Data beyond
/// step * height is ignored, as trailing bytes of a PointCloud2 are; less is rejected.
/// Multi-byte pixels of a big-endian image (is_bigendian != 0) are byte-swapped.
/// @throws ConversionError if the encoding is unsupported, width or height is 0,
///   step < width * bytes per pixel, or data.size() < step * height.
cv::Mat ToCvMat(const sensor_msgs::msg::Image& image);

/// An Image of `mat` with `encoding` and `header`, tightly packed
/// (step = width * bytes per pixel), in host byte order (little-endian on our targets).
/// `mat` may be a non-continuous view (an ROI); its rows are copied.
/// @throws ConversionError if the encoding is unsupported, mat is empty or not 2-D,
///   or mat.type() differs from CvTypeForEncoding(encoding).
sensor_msgs::msg::Image ToImageMsg(const cv::Mat& mat, const std::string& encoding,
                                   const std_msgs::msg::Header& header);

/// An rgb8 or bgr8 image as an RGB CV_8UC3 cv::Mat (bgr8 is converted): what a consumer of
/// camera images (synthesis, the learned policy, dataset tools) accepts.
/// @throws std::invalid_argument "<what> must be rgb8 or bgr8, got '<encoding>'";
///   ConversionError for a malformed image (ToCvMat).
cv::Mat RgbFromImage(const sensor_msgs::msg::Image& image, const std::string& what);

/// A 16UC1 (or mono16) instance buffer as a CV_16UC1 cv::Mat.
/// @throws std::invalid_argument "<what> must be 16UC1, got '<encoding>'"; ConversionError
///   for a malformed image.
cv::Mat InstancesFromImage(const sensor_msgs::msg::Image& image, const std::string& what);

/// A 32FC1 depth image (m along the optical axis) as a CV_32FC1 cv::Mat.
/// @throws std::invalid_argument "<what> must be 32FC1, got '<encoding>'"; ConversionError
///   for a malformed image.
cv::Mat DepthFromImage(const sensor_msgs::msg::Image& image, const std::string& what);

}  // namespace svr::msgs
