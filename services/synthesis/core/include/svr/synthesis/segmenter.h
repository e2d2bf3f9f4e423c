#pragma once

// Segmentation of the virtual objects in the virtual image (issue 7, step 3). The paper uses
// YOLOv5 boxes prompting SAM; the renderer's instance buffer gives the exact masks for free, so
// that is the default. A learned backend would implement the same interface.

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace svr::synthesis {

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  /// CV_8UC1 mask of the virtual image's size: 255 on the virtual objects, 0 elsewhere.
  /// @p virtual_rgb is CV_8UC3; @p virtual_instances (CV_16UC1, the renderer's instance ids,
  /// may be empty for a backend that does not use it); @p object_ids are the instance ids of
  /// the virtual objects to paste (the obstacles of the virtual world).
  /// @throws std::invalid_argument for inputs the backend cannot use.
  virtual cv::Mat Segment(const cv::Mat& virtual_rgb, const cv::Mat& virtual_instances,
                          const std::vector<std::uint16_t>& object_ids) const = 0;
};

/// Exact masks from the instance buffer: the pixels whose id is one of @p object_ids.
class InstanceBufferSegmenter final : public Segmenter {
 public:
  /// @throws std::invalid_argument if @p virtual_instances is empty, not CV_16UC1, or not the
  ///   size of @p virtual_rgb.
  cv::Mat Segment(const cv::Mat& virtual_rgb, const cv::Mat& virtual_instances,
                  const std::vector<std::uint16_t>& object_ids) const override;
};

/// The instance ids >= @p min_instance that occur in @p instances (CV_16UC1, may be empty),
/// ascending, each once: the objects to paste when every instance from min_instance up is one.
/// @throws std::invalid_argument if @p instances is neither empty nor CV_16UC1, or
///   @p min_instance < 1 (id 0 is the sky).
std::vector<std::uint16_t> InstanceIdsAtLeast(const cv::Mat& instances, int min_instance);

}  // namespace svr::synthesis
