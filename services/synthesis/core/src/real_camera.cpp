#include "svr/synthesis/real_camera.h"

#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

#include "svr/synthesis/synthesizer.h"

namespace svr::synthesis {

std::string DescribePinhole(const MountedCamera& k) {
  std::ostringstream text;
  text << k.width << "x" << k.height << std::fixed << std::setprecision(1) << ", fx " << k.fx << " fy " << k.fy
       << " cx " << k.cx << " cy " << k.cy;
  return text.str();
}

bool SamePinhole(const MountedCamera& a, const MountedCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

void RequireRealImageSize(const cv::Mat& image, const cv::Size& camera, const std::string& what) {
  if (image.size() != camera) {
    throw std::invalid_argument(what + " is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                ", the camera " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
}

void RequireVirtualImageSize(const cv::Mat& image, const cv::Size& camera, const std::string& what) {
  try {
    OverscanOf(image.size(), camera);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + e.what() + " (the camera's)");
  }
}

RealCamera::RealCamera(const MountedCamera& configured) : intrinsics_(configured) {}

bool RealCamera::Receive(const MountedCamera& received) {
  if (SamePinhole(received, intrinsics_)) return false;
  received.Validate();
  intrinsics_ = received;
  update_ = received;
  return true;
}

std::optional<MountedCamera> RealCamera::TakeUpdate() {
  std::optional<MountedCamera> update = std::move(update_);
  update_.reset();
  return update;
}

}  // namespace svr::synthesis
