#pragma once

// Every N-th AR image and the real frame it was composited on, written as PNG for people to
// look at (datasets come from bags: `svr bag export`). A file that cannot be written is
// reported to the caller, never thrown: saving must not stop the synthesis.

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace svr::synthesis {

class ArFrameSaver {
 public:
  /// Saves every @p every-th AR frame into @p dir, creating the folder if it is missing.
  /// @throws std::invalid_argument "save_every must be >= 1, got <every>", or "cannot create
  ///   the folder '<dir>' for saved AR frames[: <reason>]".
  ArFrameSaver(std::string dir, int every);

  /// Whether AR frame @p number (from 1) is one to save: a multiple of every.
  bool Saves(std::uint64_t number) const;

  /// Writes @p ar_rgb and @p real_rgb (CV_8UC3, R G B) as ar_<n>.png and real_<n>.png, n =
  /// @p number in six digits. @returns nullopt when both were written, else why not
  /// ("cannot write <path>" or OpenCV's message); the ar_ file may then exist alone.
  std::optional<std::string> Save(std::uint64_t number, const cv::Mat& real_rgb, const cv::Mat& ar_rgb) const;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::uint64_t every_;
};

}  // namespace svr::synthesis
