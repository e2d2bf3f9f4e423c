#pragma once

// The virtual world publishes each rendered instant as separate images (colour, instance
// buffer and, for the depth warp, depth) within microseconds of each other. The joiner puts the
// parts of one stamp together and hands out a frame once it is complete; parts whose partners
// never come are dropped and counted.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace svr::synthesis {

/// The images rendered for one instant.
struct VirtualFrame {
  cv::Mat rgb;        ///< CV_8UC3
  cv::Mat instances;  ///< CV_16UC1
  cv::Mat depth;      ///< CV_32FC1, only with the depth warp
};

enum class VirtualPart { kRgb, kInstances, kDepth };

/// "virtual image", "virtual instances" or "virtual depth": the part in logs and counters.
const char* NameOf(VirtualPart part);

class VirtualFrameJoiner {
 public:
  /// Incomplete stamps kept by default: a few, as both parts arrive almost together.
  static constexpr std::size_t kDefaultMaxIncomplete = 4;

  /// What one Add() gave.
  struct Joined {
    std::optional<VirtualFrame> complete;  ///< the frame the part completed, if it did
    /// Stamps dropped incomplete: older than the completed one (their partner was lost), or
    /// beyond max_incomplete.
    std::size_t dropped_incomplete = 0;
  };

  /// @p needs_depth: a frame is complete only with its depth as well.
  /// @throws std::invalid_argument if @p max_incomplete < 1.
  explicit VirtualFrameJoiner(bool needs_depth, std::size_t max_incomplete = kDefaultMaxIncomplete);

  /// Adds @p part of the frame stamped @p stamp_ns (a later one of the same part replaces it).
  Joined Add(std::int64_t stamp_ns, VirtualPart part, cv::Mat image);

  /// Stamps waiting for a part.
  std::size_t incomplete() const { return incomplete_.size(); }

 private:
  bool IsComplete(const VirtualFrame& frame) const;

  bool needs_depth_;
  std::size_t max_incomplete_;
  std::map<std::int64_t, VirtualFrame> incomplete_;  // by stamp
};

}  // namespace svr::synthesis
