#include "cil_commands.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/config.h"
#include "svr/cil/command.h"
#include "svr/cil/grad_cam.h"
#include "svr/cil/inference.h"
#include "svr/cil/input.h"
#include "svr/cil/model_io.h"
#include "svr/cil/training_dataset.h"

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

namespace {

/// Frames below this speed, m/s, count as standing: where a driver that never starts fails.
constexpr double kStandstillMps = 0.05;
/// Throttle above this counts as pressed (the expert's cruise throttle is well above it).
constexpr double kPressed = 0.05;

/// Sums over one group of frames.
struct Agreement {
  std::size_t frames = 0;
  cil::Action label_sum, network_sum, abs_error_sum;
  std::size_t expert_pressed = 0;
  std::size_t both_pressed = 0;  ///< the expert pressed throttle and so would the post-processed action
  double speed_abs_error_sum = 0;

  void Add(const cil::TrainingSample& sample, const cil::Decision& decision) {
    ++frames;
    const cil::Action label{sample.steer, sample.throttle, sample.brake};
    label_sum = {label_sum.steer + label.steer, label_sum.throttle + label.throttle, label_sum.brake + label.brake};
    const cil::Action& out = decision.network;
    network_sum = {network_sum.steer + out.steer, network_sum.throttle + out.throttle, network_sum.brake + out.brake};
    abs_error_sum = {abs_error_sum.steer + std::abs(out.steer - label.steer),
                     abs_error_sum.throttle + std::abs(out.throttle - label.throttle),
                     abs_error_sum.brake + std::abs(out.brake - label.brake)};
    if (label.throttle > kPressed) {
      ++expert_pressed;
      if (decision.action.throttle > kPressed) ++both_pressed;
    }
    speed_abs_error_sum += std::abs(decision.predicted_speed_mps - sample.speed_mps);
  }

  void Print(const char* name) const {
    if (frames == 0) {
      std::printf("| %-10s | 0 | - | - | - | - | - | - | - |\n", name);
      return;
    }
    const double n = static_cast<double>(frames);
    std::printf("| %-10s | %zu | %+.3f / %+.3f | %.3f / %.3f | %.3f / %.3f | %.3f %.3f %.3f | ", name, frames,
                label_sum.steer / n, network_sum.steer / n, label_sum.throttle / n, network_sum.throttle / n,
                label_sum.brake / n, network_sum.brake / n, abs_error_sum.steer / n, abs_error_sum.throttle / n,
                abs_error_sum.brake / n);
    if (expert_pressed > 0) {
      std::printf("%.1f %% (%zu/%zu) | ", 100.0 * static_cast<double>(both_pressed) / static_cast<double>(expert_pressed),
                  both_pressed, expert_pressed);
    } else {
      std::printf("- | ");
    }
    std::printf("%.3f |\n", speed_abs_error_sum / n);
  }
};

}  // namespace

int CilEvaluate(const EvaluateCommand& command) {
  cil::TrainingDataset dataset;
  std::unique_ptr<cil::CilInference> inference;
  try {
    inference = std::make_unique<cil::CilInference>(command.model);
    dataset = cil::LoadTrainingDatasets(command.datasets, [](const cil::DatasetFolder& folder) {
      std::fprintf(stderr, "loaded %s: %zu frames\n", folder.path.c_str(), folder.samples);
    });
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "svr cil evaluate: %s\n", error.what());
    return 2;
  } catch (const cil::ModelFileError& error) {
    std::fprintf(stderr, "svr cil evaluate: %s\n", error.what());
    return 2;
  } catch (const cil::DatasetError& error) {
    std::fprintf(stderr, "svr cil evaluate: %s\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr cil evaluate: %s\n", error.what());
    return 2;
  }
  std::array<Agreement, cil::kCommandCount> per_command;
  Agreement standing, all;
  for (std::size_t i = 0; i < dataset.samples.size(); ++i) {
    const cil::TrainingSample& sample = dataset.samples[i];
    const cil::Decision decision = inference->DecideOnNetworkInput(sample.image, sample.speed_mps, sample.command);
    per_command[cil::BranchIndex(sample.command)].Add(sample, decision);
    if (std::abs(sample.speed_mps) < kStandstillMps) standing.Add(sample, decision);
    all.Add(sample, decision);
    if ((i + 1) % 500 == 0) std::fprintf(stderr, "%zu / %zu frames\n", i + 1, dataset.samples.size());
  }
  std::printf("model %s on %zu frames (network output before post-processing; label / network means)\n\n",
              command.model.c_str(), dataset.samples.size());
  std::printf("| frames | n | steer | throttle | brake | MAE steer throttle brake | throttle pressed where the expert did | speed branch MAE, m/s |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  const std::vector<std::string> names = GradCamCommandNames();
  for (std::size_t b = 0; b < per_command.size(); ++b) per_command[b].Print(names[b].c_str());
  standing.Print("standing");
  all.Print("all");
  return 0;
}

}  // namespace svr::cli
