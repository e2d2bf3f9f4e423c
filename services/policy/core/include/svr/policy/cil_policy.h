#pragma once

// The learned driver (DESIGN.md "IL"): conditional imitation learning (Codevilla et al. 2018,
// carla-simulator/imitation-learning) on the newest camera image, the measured speed and the
// route planner's command, through svr::cil::CilInference on the caller's thread. Not
// privileged: of PolicyInput it reads camera, now_ns, ego_speed_mps and command only. Built
// as svr_policy_cil (links libtorch); this header includes no torch.
//
// Each Decide, in this order (the first that applies gives the decision):
//   1. no image, or one older than max_image_age_s (or stamped that far ahead of now_ns)
//        -> brake ("never drive blind"), counted;
//   2. an image that is empty, not CV_8UC3, or not 320 x 240 (cil::kCameraWidth x
//      kCameraHeight, the network's camera)                      -> brake, counted;
//   3. a non-finite speed                                         -> brake, counted;
//   4. the network on the image's crop, the speed and the command's branch, then CIL's
//      post-processing (svr/cil/post_processing.h: brake below 0.1 zeroed, brake zeroed when
//      the throttle is larger, throttle cut above the target speed);
//   5. a non-finite network output -> brake, counted; anything the inference throws -> brake,
//      counted. Otherwise the action clamped to the actuator ranges is the decision.
// A brake is full brake, steer 0, throttle 0, with a reason saying why. Decide never throws.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "svr/cil/inference.h"
#include "svr/cil/network_config.h"
#include "svr/policy/policy.h"
#include "svr/policy/policy_node_config.h"

namespace svr::policy {

/// DriveDecision::reason of each CilPolicy outcome. Fixed strings: the node logs a reason
/// when it changes, so a reason must not carry a changing number.
inline constexpr char kCilNoImageReason[] = "cil: no camera image yet: braking";
inline constexpr char kCilStaleImageReason[] = "cil: camera image too old: braking";
inline constexpr char kCilBadImageReason[] = "cil: camera image rejected: braking";
inline constexpr char kCilBadSpeedReason[] = "cil: non-finite speed: braking";
inline constexpr char kCilBadOutputReason[] = "cil: non-finite network output: braking";
inline constexpr char kCilFailedReason[] = "cil: inference failed: braking";

struct CilPolicyConfig {
  /// The model archive (svr/cil/model_io.h; its side file is model_path + ".json").
  std::string model_path;
  /// s, (0, 10]: an image older than this (now_ns - stamp_ns) is not driven on. The default
  /// is about 4 frames of the 15 Hz camera: one lost frame and the synthesis latency pass.
  double max_image_age_s = 0.25;
  /// m/s, > 0: above it the throttle is cut (cil::PostProcessConfig::speed_limit_mps); the
  /// scenario's EgoSpec::target_speed_mps.
  double target_speed_mps = 0.5;
  /// Threads of one forward pass (cil::InferenceConfig::threads, process-wide), >= 1.
  int threads = 1;

  /// max_image_age_s in whole ns.
  std::int64_t MaxImageAgeNs() const;
  /// Whether an image stamped @p stamp_ns may be driven on at @p now_ns: at most
  /// max_image_age_s old, and not stamped that far ahead either.
  bool IsFresh(std::int64_t stamp_ns, std::int64_t now_ns) const;
  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

/// Why an image cannot be driven on (step 2 above).
enum class ImageProblem : std::uint8_t {
  kNone = 0,
  kEmpty,      ///< no pixels
  kWrongType,  ///< not CV_8UC3
  kWrongSize,  ///< not 320 x 240
};

/// "none", "empty", "wrong type", "wrong size".
const char* ToString(ImageProblem problem);

/// The first problem of @p rgb in the order empty, type, size; kNone for an image the
/// network takes.
ImageProblem CheckCameraImage(const cv::Mat& rgb);

/// "<width> x <height>, <channels> channels of depth <CV depth>" of @p image, then what the
/// network takes: for a log line about a rejected image.
std::string DescribeCameraImage(const cv::Mat& image);

/// What CilPolicy counted since construction.
struct CilPolicyStats {
  std::uint64_t decisions = 0;           ///< network decisions driven on (step 4 reached and passed 5)
  std::uint64_t braked_no_image = 0;     ///< step 1, no image
  std::uint64_t braked_stale_image = 0;  ///< step 1, too old or too far ahead
  std::uint64_t rejected_empty = 0;      ///< step 2
  std::uint64_t rejected_type = 0;
  std::uint64_t rejected_size = 0;
  std::uint64_t non_finite_speed = 0;    ///< step 3
  std::uint64_t non_finite_output = 0;   ///< step 5
  std::uint64_t failed = 0;              ///< step 5: the inference threw
  /// Wall time of step 4 (crop, forward pass, post-processing), ms: nearest-rank median and
  /// 99th percentile over the last kCilTimingWindow network decisions; 0 before the first.
  double decide_p50_ms = 0;
  double decide_p99_ms = 0;
  double decide_max_ms = 0;  ///< the largest in that window

  std::uint64_t rejected_images() const { return rejected_empty + rejected_type + rejected_size; }
  /// The heartbeat counters: name ("cil decisions", ..., "cil decide_p99_us") and value.
  std::vector<std::pair<std::string, std::uint64_t>> Counters() const;
  /// "<n> decisions; decide p50 <a> ms, p99 <b> ms, max <c> ms (last <w>)", for the log.
  std::string DecideTimes() const;
};

/// Network decisions the timing percentiles of CilPolicyStats are taken over.
inline constexpr std::size_t kCilTimingWindow = 1000;

class CilPolicy : public Policy {
 public:
  /// Loads the model. @throws std::invalid_argument for an invalid @p config, or naming the
  ///   model file and why for one that cannot be loaded (missing, not a model, a side file of
  ///   another architecture, tensors of other shapes).
  explicit CilPolicy(const CilPolicyConfig& config);
  ~CilPolicy() override;
  CilPolicy(const CilPolicy&) = delete;
  CilPolicy& operator=(const CilPolicy&) = delete;

  /// The recipe of the file comment. Not thread-safe: one thread at a time.
  DriveDecision Decide(const PolicyInput& input) override;
  std::string name() const override { return "cil"; }
  bool privileged() const override { return false; }

  /// The counters and the decide-time percentiles of the window.
  CilPolicyStats stats() const;
  /// The network's last decision (before and after post-processing, predicted speed); none
  /// before the first network decision. A later brake does not clear it.
  const std::optional<cil::Decision>& last_network_decision() const { return last_network_; }
  /// The loaded network's configuration.
  const cil::NetworkConfig& network_config() const;
  const CilPolicyConfig& config() const { return config_; }
  /// "model <file> (width x<w>), images older than <s> s braked, throttle cut above <v> m/s".
  std::string Describe() const;

 private:
  CilPolicyConfig config_;
  std::unique_ptr<cil::CilInference> inference_;
  CilPolicyStats stats_;
  std::optional<cil::Decision> last_network_;
  std::vector<double> decide_ms_;  // ring of the last kCilTimingWindow
  std::size_t next_timing_ = 0;
};

/// The learned driver of the node's cil section @p config, its throttle cut at
/// @p target_speed_mps (the scenario's cruise speed).
/// @throws std::invalid_argument without a model, or as CilPolicy's constructor.
std::unique_ptr<CilPolicy> MakeCilPolicy(const CilNodeConfig& config, double target_speed_mps);

}  // namespace svr::policy
