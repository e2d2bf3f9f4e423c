#include "svr/synthesis/segmenter.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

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

std::vector<std::uint16_t> InstanceIdsAtLeast(const cv::Mat& instances, int min_instance) {
  const std::string where = "InstanceIdsAtLeast";
  if (min_instance < 1) {
    throw std::invalid_argument(where + ": min_instance must be >= 1 (0 is the sky), got " +
                                std::to_string(min_instance));
  }
  if (instances.empty()) return {};
  detail::RequireImage(instances, CV_16UC1, where, "instances");
  std::vector<bool> present(std::size_t{std::numeric_limits<std::uint16_t>::max()} + 1, false);
  for (int row = 0; row < instances.rows; ++row) {
    const auto* id = instances.ptr<std::uint16_t>(row);
    for (int col = 0; col < instances.cols; ++col) present[id[col]] = true;
  }
  std::vector<std::uint16_t> ids;
  for (std::size_t id = static_cast<std::size_t>(min_instance); id < present.size(); ++id) {
    if (present[id]) ids.push_back(static_cast<std::uint16_t>(id));
  }
  return ids;
}

}  // namespace svr::synthesis
