#include "svr/synthesis/virtual_frame_joiner.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace svr::synthesis {

const char* NameOf(VirtualPart part) {
  switch (part) {
    case VirtualPart::kRgb: return "virtual image";
    case VirtualPart::kInstances: return "virtual instances";
    case VirtualPart::kDepth: return "virtual depth";
  }
  return "virtual part";
}

VirtualFrameJoiner::VirtualFrameJoiner(bool needs_depth, std::size_t max_incomplete)
    : needs_depth_(needs_depth), max_incomplete_(max_incomplete) {
  if (max_incomplete < 1) {
    throw std::invalid_argument("VirtualFrameJoiner: max_incomplete must be >= 1, got 0");
  }
}

bool VirtualFrameJoiner::IsComplete(const VirtualFrame& frame) const {
  return !frame.rgb.empty() && !frame.instances.empty() && (!needs_depth_ || !frame.depth.empty());
}

VirtualFrameJoiner::Joined VirtualFrameJoiner::Add(std::int64_t stamp_ns, VirtualPart part, cv::Mat image) {
  Joined joined;
  VirtualFrame& frame = incomplete_[stamp_ns];
  switch (part) {
    case VirtualPart::kRgb: frame.rgb = std::move(image); break;
    case VirtualPart::kInstances: frame.instances = std::move(image); break;
    case VirtualPart::kDepth: frame.depth = std::move(image); break;
  }
  if (IsComplete(frame)) {
    joined.complete = std::move(frame);
    incomplete_.erase(stamp_ns);
    // Older stamps will never be completed: their partner was lost.
    while (!incomplete_.empty() && incomplete_.begin()->first < stamp_ns) {
      incomplete_.erase(incomplete_.begin());
      ++joined.dropped_incomplete;
    }
  }
  while (incomplete_.size() > max_incomplete_) {
    incomplete_.erase(incomplete_.begin());
    ++joined.dropped_incomplete;
  }
  return joined;
}

}  // namespace svr::synthesis
