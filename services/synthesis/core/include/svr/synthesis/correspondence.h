#pragma once

// A point correspondence between the virtual and the real camera image of one instant.
// Pixel coordinates as in OpenCV and ROS: (x, y) = (column, row), pixel centres at integers.

#include <vector>

#include <opencv2/core/types.hpp>

namespace svr::synthesis {

struct Correspondence {
  cv::Point2f virtual_px;  ///< in the virtual image
  cv::Point2f real_px;     ///< the same scene point in the real image
  float score = 1;         ///< matcher confidence, larger is better (scale depends on matcher)
};

using Correspondences = std::vector<Correspondence>;

}  // namespace svr::synthesis
