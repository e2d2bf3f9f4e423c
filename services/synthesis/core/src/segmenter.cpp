#include "svr/synthesis/segmenter.h"

#include <algorithm>
#include <stdexcept>

#include "image_checks.h"

namespace svr::synthesis {

cv::Mat InstanceBufferSegmenter::Segment(const cv::Mat& virtual_rgb,
                                         const cv::Mat& virtual_instances,
                                         const std::vector<std::uint16_t>& object_ids) const {
  const std::string where = "InstanceBufferSegmenter::Segment";
  detail::RequireImage(virtual_rgb, CV_8UC3, where, "virtual_rgb");
  detail::RequireImage(virtual_instances, CV_16UC1, where, "virtual_instances");
  detail::RequireSameSize(virtual_instances, virtual_rgb, where, "virtual_instances",
                          "virtual_rgb");
  // Id 0 is the renderer's "no surface" (sky): asking for it would paste the sky.
  if (std::find(object_ids.begin(), object_ids.end(), 0) != object_ids.end()) {
    throw std::invalid_argument(where + ": object id 0 is the renderer's 'no instance' (sky)");
  }
  std::vector<std::uint16_t> ids = object_ids;
  std::sort(ids.begin(), ids.end());
  cv::Mat mask(virtual_instances.size(), CV_8UC1, cv::Scalar(0));
  for (int row = 0; row < mask.rows; ++row) {
    const auto* id = virtual_instances.ptr<std::uint16_t>(row);
    auto* out = mask.ptr<std::uint8_t>(row);
    for (int col = 0; col < mask.cols; ++col) {
      if (std::binary_search(ids.begin(), ids.end(), id[col])) out[col] = 255;
    }
  }
  return mask;
}

}  // namespace svr::synthesis
