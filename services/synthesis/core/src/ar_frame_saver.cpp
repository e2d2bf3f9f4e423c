#include "svr/synthesis/ar_frame_saver.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace svr::synthesis {
namespace {

std::uint64_t CheckedEvery(int every) {
  if (every < 1) throw std::invalid_argument("save_every must be >= 1, got " + std::to_string(every));
  return static_cast<std::uint64_t>(every);
}

}  // namespace

ArFrameSaver::ArFrameSaver(std::string dir, int every) : dir_(std::move(dir)), every_(CheckedEvery(every)) {
  std::error_code error;
  std::filesystem::create_directories(dir_, error);
  if (!std::filesystem::is_directory(dir_)) {
    throw std::invalid_argument("cannot create the folder '" + dir_ + "' for saved AR frames" +
                                (error ? ": " + error.message() : std::string()));
  }
}

bool ArFrameSaver::Saves(std::uint64_t number) const { return number % every_ == 0; }

std::optional<std::string> ArFrameSaver::Save(std::uint64_t number, const cv::Mat& real_rgb,
                                              const cv::Mat& ar_rgb) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06llu.png", static_cast<unsigned long long>(number));
  try {
    for (const auto& [prefix, rgb] : {std::pair{"ar_", &ar_rgb}, std::pair{"real_", &real_rgb}}) {
      cv::Mat bgr;
      cv::cvtColor(*rgb, bgr, cv::COLOR_RGB2BGR);
      const std::string path = dir_ + "/" + prefix + name;
      if (!cv::imwrite(path, bgr)) return "cannot write " + path;
    }
  } catch (const cv::Exception& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace svr::synthesis
