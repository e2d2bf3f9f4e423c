#include "svr/msgs/image.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

constexpr bool kHostIsBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

struct EncodingEntry {
  const char* name;
  int cv_type;
};

constexpr EncodingEntry kEncodings[] = {
    {"rgb8", CV_8UC3},   {"bgr8", CV_8UC3},    {"rgba8", CV_8UC4}, {"bgra8", CV_8UC4},
    {"mono8", CV_8UC1},  {"mono16", CV_16UC1}, {"8UC1", CV_8UC1},  {"8UC3", CV_8UC3},
    {"8UC4", CV_8UC4},   {"16UC1", CV_16UC1},  {"32FC1", CV_32FC1},
};

std::string SupportedEncodings() {
  std::string list;
  for (const auto& entry : kEncodings) {
    if (!list.empty()) list += ", ";
    list += entry.name;
  }
  return list;
}

// Reverses the bytes of each of the `count` elements of `element_size` bytes at `data`.
void SwapBytes(std::uint8_t* data, std::size_t count, std::size_t element_size) {
  for (std::size_t i = 0; i < count; ++i) {
    std::reverse(data + i * element_size, data + (i + 1) * element_size);
  }
}

}  // namespace

int CvTypeForEncoding(const std::string& encoding) {
  for (const auto& entry : kEncodings) {
    if (encoding == entry.name) return entry.cv_type;
  }
  throw ConversionError("Image: encoding '" + encoding + "' is not supported (supported: " +
                        SupportedEncodings() + ")");
}

cv::Mat ToCvMat(const sensor_msgs::msg::Image& image) {
  const int type = CvTypeForEncoding(image.encoding());
  const std::uint64_t width = image.width();
  const std::uint64_t height = image.height();
  const std::uint64_t step = image.step();
  if (width == 0 || height == 0) {
    throw ConversionError("Image: width " + std::to_string(width) + " x height " +
                          std::to_string(height) + " is empty");
  }
  if (width > INT_MAX || height > INT_MAX) {
    throw ConversionError("Image: width " + std::to_string(width) + " x height " +
                          std::to_string(height) + " exceeds cv::Mat's int dimensions");
  }
  const std::uint64_t pixel_bytes = CV_ELEM_SIZE(type);
  const std::uint64_t row_bytes = width * pixel_bytes;
  if (step < row_bytes) {
    throw ConversionError("Image: step " + std::to_string(step) + " < width " +
                          std::to_string(width) + " * " + std::to_string(pixel_bytes) +
                          " bytes per pixel (" + image.encoding() + ")");
  }
  if (image.data().size() < step * height) {
    throw ConversionError("Image: data size " + std::to_string(image.data().size()) + " < step " +
                          std::to_string(step) + " * height " + std::to_string(height));
  }

  cv::Mat mat(static_cast<int>(height), static_cast<int>(width), type);
  for (std::uint64_t row = 0; row < height; ++row) {
    std::memcpy(mat.ptr(static_cast<int>(row)), image.data().data() + row * step, row_bytes);
  }
  const std::size_t channel_bytes = CV_ELEM_SIZE1(type);
  const bool image_is_bigendian = image.is_bigendian() != 0;
  if (channel_bytes > 1 && image_is_bigendian != kHostIsBigEndian) {
    SwapBytes(mat.data, mat.total() * mat.channels(), channel_bytes);  // mat is continuous
  }
  return mat;
}

sensor_msgs::msg::Image ToImageMsg(const cv::Mat& mat, const std::string& encoding,
                                   const std_msgs::msg::Header& header) {
  const int type = CvTypeForEncoding(encoding);
  if (mat.empty()) {
    throw ConversionError("Image: cv::Mat is empty (encoding '" + encoding + "')");
  }
  if (mat.dims != 2) {
    throw ConversionError("Image: cv::Mat has " + std::to_string(mat.dims) +
                          " dimensions, expected 2");
  }
  if (mat.type() != type) {
    throw ConversionError("Image: cv::Mat type " + cv::typeToString(mat.type()) +
                          " does not match encoding '" + encoding + "' (" +
                          cv::typeToString(type) + ")");
  }
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(mat.cols) * mat.elemSize();
  if (row_bytes > UINT32_MAX) {
    throw ConversionError("Image: step " + std::to_string(row_bytes) + " exceeds uint32");
  }

  sensor_msgs::msg::Image image;
  image.header(header);
  image.height(static_cast<std::uint32_t>(mat.rows));
  image.width(static_cast<std::uint32_t>(mat.cols));
  image.encoding(encoding);
  image.is_bigendian(kHostIsBigEndian ? 1 : 0);
  image.step(static_cast<std::uint32_t>(row_bytes));
  image.data().resize(row_bytes * mat.rows);
  for (int row = 0; row < mat.rows; ++row) {
    std::memcpy(image.data().data() + row * row_bytes, mat.ptr(row), row_bytes);
  }
  return image;
}

cv::Mat RgbFromImage(const sensor_msgs::msg::Image& image, const std::string& what) {
  if (image.encoding() != "rgb8" && image.encoding() != "bgr8") {
    throw std::invalid_argument(what + " must be rgb8 or bgr8, got '" + image.encoding() + "'");
  }
  cv::Mat mat = ToCvMat(image);
  if (image.encoding() == "bgr8") cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  return mat;
}

cv::Mat InstancesFromImage(const sensor_msgs::msg::Image& image, const std::string& what) {
  if (image.encoding() != "16UC1" && image.encoding() != "mono16") {
    throw std::invalid_argument(what + " must be 16UC1, got '" + image.encoding() + "'");
  }
  return ToCvMat(image);
}

cv::Mat DepthFromImage(const sensor_msgs::msg::Image& image, const std::string& what) {
  if (image.encoding() != "32FC1") {
    throw std::invalid_argument(what + " must be 32FC1, got '" + image.encoding() + "'");
  }
  return ToCvMat(image);
}

}  // namespace svr::msgs
