#pragma once

// Input checks shared by the stages: every public entry point rejects bad images with a
// std::invalid_argument that names the function, the argument and what was wrong.

#include <string>

#include <opencv2/core/mat.hpp>

namespace svr::synthesis::detail {

/// "CV_8UC3"-style name of an OpenCV type.
std::string TypeName(int type);

/// @throws std::invalid_argument "<where>: <what> must be <type>, got ..." if @p image is empty
///   or of another type.
void RequireImage(const cv::Mat& image, int type, const std::string& where,
                  const std::string& what);

/// @throws std::invalid_argument if @p image's size differs from @p reference's.
void RequireSameSize(const cv::Mat& image, const cv::Mat& reference, const std::string& where,
                     const std::string& what, const std::string& reference_what);

}  // namespace svr::synthesis::detail
