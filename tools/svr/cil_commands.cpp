#include "cil_commands.h"

#include <cstdio>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/config.h"
#include "svr/cil/command.h"
#include "svr/cil/grad_cam.h"
#include "svr/cil/input.h"
#include "svr/cil/model_io.h"

namespace svr::cli {

namespace {

/// --command's names: the paper's wording ("follow") for follow lane.
cil::Command CommandNamed(const std::string& name) {
  const std::vector<std::string> names = GradCamCommandNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return cil::kCommands[i];
  }
  throw std::invalid_argument("--command " + name + " is not one of follow, left, right, straight");
}

/// The camera image as CropAndResize takes it: RGB.
cv::Mat ReadCameraImage(const std::string& path) {
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::invalid_argument("--image " + path + " is missing or does not decode");
  if (bgr.cols != cil::kCameraWidth || bgr.rows != cil::kCameraHeight) {
    throw std::invalid_argument("--image " + path + " is " + std::to_string(bgr.cols) + " x " +
                                std::to_string(bgr.rows) + ", expected the camera's " +
                                std::to_string(cil::kCameraWidth) + " x " + std::to_string(cil::kCameraHeight));
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace

std::vector<std::string> GradCamCommandNames() { return {"follow", "left", "right", "straight"}; }

int CilGradCam(const GradCamCommand& command) {
  cil::GradCamResult result;
  cv::Mat rgb;
  cil::GradCamConfig config;
  try {
    const cil::Command branch = CommandNamed(command.command);
    config.target = cil::GradCamTargetFromString(command.target);
    config.conv = command.layer;
    config.Validate();
    rgb = ReadCameraImage(command.image);
    cil::GradCam cam(command.model);
    result = cam.Compute(rgb, command.speed_mps, branch, config);
  } catch (const ConfigError& error) {  // the side file
    std::fprintf(stderr, "svr cil grad-cam: %s\n", error.what());
    return 2;
  } catch (const cil::ModelFileError& error) {  // the archive
    std::fprintf(stderr, "svr cil grad-cam: %s\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr cil grad-cam: %s\n", error.what());
    return 2;
  }
  cv::Mat bgr;
  cv::cvtColor(cil::RenderOverlay(rgb, result.camera_map), bgr, cv::COLOR_RGB2BGR);
  bool written = false;
  try {
    written = cv::imwrite(command.out, bgr);
  } catch (const cv::Exception& error) {  // e.g. an extension OpenCV has no writer for
    std::fprintf(stderr, "svr cil grad-cam: %s\n", error.what());
  }
  if (!written) {
    std::fprintf(stderr, "svr cil grad-cam: cannot write %s\n", command.out.c_str());
    return 1;
  }
  std::printf("%s %s %.4f, conv %d, map peak %.4g%s; wrote %s\n", command.command.c_str(),
              cil::ToString(config.target), result.target_value, config.conv, result.peak,
              result.peak > 0 ? "" : " (no positive evidence: the map is all zeros)", command.out.c_str());
  return 0;
}

}  // namespace svr::cli
