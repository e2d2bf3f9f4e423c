#include "image_checks.h"

#include <stdexcept>

#include <opencv2/core.hpp>

namespace svr::synthesis::detail {

std::string TypeName(int type) { return cv::typeToString(type); }

void RequireImage(const cv::Mat& image, int type, const std::string& where,
                  const std::string& what) {
  if (image.empty()) {
    throw std::invalid_argument(where + ": " + what + " is empty");
  }
  if (image.type() != type || image.dims != 2) {
    throw std::invalid_argument(where + ": " + what + " must be " + TypeName(type) + ", got " +
                                TypeName(image.type()));
  }
}

void RequireSameSize(const cv::Mat& image, const cv::Mat& reference, const std::string& where,
                     const std::string& what, const std::string& reference_what) {
  if (image.size() != reference.size()) {
    throw std::invalid_argument(where + ": " + what + " is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + " but " + reference_what + " is " +
                                std::to_string(reference.cols) + "x" +
                                std::to_string(reference.rows));
  }
}

}  // namespace svr::synthesis::detail
