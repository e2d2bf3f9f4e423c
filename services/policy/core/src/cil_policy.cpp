#include "svr/policy/cil_policy.h"

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "svr/cil/command.h"
#include "svr/cil/input.h"

namespace svr::policy {

namespace {

constexpr double kMaxImageAgeLimitS = 10.0;  // a config beyond this is a mistake, not a choice
constexpr double kNsPerS = 1e9;

DriveDecision Brake(HighLevelCommand command, const char* reason) {
  DriveDecision decision;
  decision.actuators.brake = 1;
  decision.command = command;
  decision.reason = reason;
  return decision;
}

// Nearest-rank percentile @p p in (0, 1] of @p values (not empty); reorders them.
double NearestRank(std::vector<double>& values, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
  const std::size_t index = std::min(values.size() - 1, rank == 0 ? 0 : rank - 1);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index), values.end());
  return values[index];
}

bool Finite(const cil::Action& action) {
  return std::isfinite(action.steer) && std::isfinite(action.throttle) && std::isfinite(action.brake);
}

}  // namespace

std::int64_t CilPolicyConfig::MaxImageAgeNs() const { return static_cast<std::int64_t>(max_image_age_s * kNsPerS); }

bool CilPolicyConfig::IsFresh(std::int64_t stamp_ns, std::int64_t now_ns) const {
  const std::int64_t age_ns = now_ns - stamp_ns;
  const std::int64_t max_age_ns = MaxImageAgeNs();
  return age_ns <= max_age_ns && age_ns >= -max_age_ns;
}

void CilPolicyConfig::Validate() const {
  auto fail = [](const std::string& field, const std::string& rule, double value) {
    std::ostringstream os;
    os << "CilPolicyConfig." << field << " must be " << rule << " (got " << value << ")";
    throw std::invalid_argument(os.str());
  };
  if (model_path.empty()) throw std::invalid_argument("CilPolicyConfig.model_path is empty: the CIL driver needs a model");
  if (!(max_image_age_s > 0 && max_image_age_s <= kMaxImageAgeLimitS)) {
    fail("max_image_age_s", "in (0, 10] s", max_image_age_s);
  }
  if (!(target_speed_mps > 0 && std::isfinite(target_speed_mps))) fail("target_speed_mps", "finite and > 0 m/s", target_speed_mps);
  if (threads < 1) fail("threads", ">= 1", threads);
}

const char* ToString(ImageProblem problem) {
  switch (problem) {
    case ImageProblem::kNone: return "none";
    case ImageProblem::kEmpty: return "empty";
    case ImageProblem::kWrongType: return "wrong type";
    case ImageProblem::kWrongSize: return "wrong size";
  }
  return "unknown";
}

ImageProblem CheckCameraImage(const cv::Mat& rgb) {
  if (rgb.empty()) return ImageProblem::kEmpty;
  if (rgb.type() != CV_8UC3) return ImageProblem::kWrongType;
  if (rgb.cols != cil::kCameraWidth || rgb.rows != cil::kCameraHeight) return ImageProblem::kWrongSize;
  return ImageProblem::kNone;
}

std::string DescribeCameraImage(const cv::Mat& image) {
  std::ostringstream os;
  os << image.cols << " x " << image.rows << ", " << image.channels() << " channels of depth " << image.depth()
     << " (the network takes " << cil::kCameraWidth << " x " << cil::kCameraHeight << ", 3 channels of depth "
     << CV_8U << ": 8-bit RGB)";
  return os.str();
}

CilPolicy::CilPolicy(const CilPolicyConfig& config) : config_(config) {
  config_.Validate();
  cil::InferenceConfig inference;
  inference.post_processing.speed_limit_mps = config_.target_speed_mps;
  inference.threads = config_.threads;
  try {
    inference_ = std::make_unique<cil::CilInference>(config_.model_path, inference);
  } catch (const std::exception& error) {
    throw std::invalid_argument("cannot load the CIL model '" + config_.model_path + "': " + error.what());
  }
  decide_ms_.reserve(kCilTimingWindow);
}

CilPolicy::~CilPolicy() = default;

const cil::NetworkConfig& CilPolicy::network_config() const { return inference_->network_config(); }

std::string CilPolicy::Describe() const {
  std::ostringstream text;
  text << "model " << config_.model_path << " (width x" << network_config().width_multiplier << "), images older than "
       << config_.max_image_age_s << " s braked, throttle cut above " << config_.target_speed_mps << " m/s";
  return text.str();
}

DriveDecision CilPolicy::Decide(const PolicyInput& input) {
  const HighLevelCommand command = input.command;
  if (!input.camera) {  // (1)
    ++stats_.braked_no_image;
    return Brake(command, kCilNoImageReason);
  }
  if (!config_.IsFresh(input.camera->stamp_ns, input.now_ns)) {
    ++stats_.braked_stale_image;
    return Brake(command, kCilStaleImageReason);
  }
  switch (CheckCameraImage(input.camera->rgb)) {  // (2)
    case ImageProblem::kNone: break;
    case ImageProblem::kEmpty: ++stats_.rejected_empty; return Brake(command, kCilBadImageReason);
    case ImageProblem::kWrongType: ++stats_.rejected_type; return Brake(command, kCilBadImageReason);
    case ImageProblem::kWrongSize: ++stats_.rejected_size; return Brake(command, kCilBadImageReason);
  }
  if (!std::isfinite(input.ego_speed_mps)) {  // (3)
    ++stats_.non_finite_speed;
    return Brake(command, kCilBadSpeedReason);
  }
  cil::Decision network;
  try {  // (4)
    const auto start = std::chrono::steady_clock::now();
    network = inference_->Decide(input.camera->rgb, input.ego_speed_mps, cil::FromHighLevelCommand(command));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (decide_ms_.size() < kCilTimingWindow) {
      decide_ms_.push_back(ms);
    } else {
      decide_ms_[next_timing_] = ms;
    }
    next_timing_ = (next_timing_ + 1) % kCilTimingWindow;
  } catch (const std::exception&) {  // (5)
    ++stats_.failed;
    return Brake(command, kCilFailedReason);
  }
  last_network_ = network;
  if (!Finite(network.action)) {
    ++stats_.non_finite_output;
    return Brake(command, kCilBadOutputReason);
  }
  ++stats_.decisions;
  DriveDecision decision;
  decision.actuators.steer = std::clamp(network.action.steer, -1.0, 1.0);
  decision.actuators.throttle = std::clamp(network.action.throttle, 0.0, 1.0);
  decision.actuators.brake = std::clamp(network.action.brake, 0.0, 1.0);
  decision.command = command;
  decision.reason = std::string("cil ") + cil::ToString(cil::FromHighLevelCommand(command));
  return decision;
}

CilPolicyStats CilPolicy::stats() const {
  CilPolicyStats stats = stats_;
  if (!decide_ms_.empty()) {
    std::vector<double> window = decide_ms_;
    stats.decide_p50_ms = NearestRank(window, 0.5);
    stats.decide_p99_ms = NearestRank(window, 0.99);
    stats.decide_max_ms = *std::max_element(window.begin(), window.end());
  }
  return stats;
}

std::vector<std::pair<std::string, std::uint64_t>> CilPolicyStats::Counters() const {
  constexpr double kUsPerMs = 1e3;
  return {{"cil decisions", decisions},
          {"cil braked_no_image", braked_no_image},
          {"cil braked_stale_image", braked_stale_image},
          {"cil rejected_images", rejected_images()},
          {"cil non_finite", non_finite_speed + non_finite_output},
          {"cil failed", failed},
          {"cil decide_p50_us", static_cast<std::uint64_t>(decide_p50_ms * kUsPerMs)},
          {"cil decide_p99_us", static_cast<std::uint64_t>(decide_p99_ms * kUsPerMs)}};
}

std::string CilPolicyStats::DecideTimes() const {
  char text[160];
  std::snprintf(text, sizeof text, "%llu decisions; decide p50 %.2f ms, p99 %.2f ms, max %.2f ms (last %llu)",
                static_cast<unsigned long long>(decisions), decide_p50_ms, decide_p99_ms, decide_max_ms,
                static_cast<unsigned long long>(std::min<std::uint64_t>(decisions, kCilTimingWindow)));
  return text;
}

std::unique_ptr<CilPolicy> MakeCilPolicy(const CilNodeConfig& config, double target_speed_mps) {
  if (config.model_path.empty()) {
    throw std::invalid_argument("driver cil needs a model: give --model FILE or cil.model in the config file");
  }
  CilPolicyConfig cil;
  cil.model_path = config.model_path;
  cil.max_image_age_s = config.max_image_age_s;
  cil.target_speed_mps = target_speed_mps;
  return std::make_unique<CilPolicy>(cil);
}

}  // namespace svr::policy
