#pragma once

// A short history of the ego's virtual-frame poses from colocation, queried at arbitrary
// times: the virtual world renders its sensors and steps its scenario at its own tick and at
// per-column lidar times, which fall between (or just after) colocation's samples.
//
// Between two samples the position is interpolated linearly, the rotation by slerp and the
// twist linearly. After the newest sample the pose is extrapolated with that sample's twist
// (constant velocity in V, constant angular velocity in V: R(t) = exp([w] dt) R_newest) for
// at most PoseBufferConfig::extrapolation_horizon_ns; farther out the answer is kStale and no
// pose is given, rather than an invented one. Before the oldest sample kept there is no
// answer either (kBeforeHistory).
//
// Thread-safe: the node's pose callbacks push while its tick and render threads query.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "svr/virtual_world/pose_sample.h"

namespace svr::virtual_world {

struct PoseBufferConfig {
  /// Longest time past the newest sample that At() extrapolates, ns, >= 0. Default 100 ms:
  /// two colocation periods at a 20 Hz scan rate, short enough that a LIMO at 1 m/s drifts by
  /// at most ~10 cm under a constant-twist guess.
  std::int64_t extrapolation_horizon_ns = 100'000'000;
  /// Samples older than the newest by more than this are dropped, ns, > 0.
  std::int64_t history_ns = 2'000'000'000;
  /// Most samples kept (oldest dropped first), >= 2.
  std::size_t max_samples = 1000;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Why a sample was not stored.
enum class PushResult {
  kAccepted,
  kRejectedNonFinite,    ///< a NaN or infinite field, or a quaternion far from unit length
  kRejectedOutOfRange,   ///< finite but not WithinPoseBounds (pose_sample.h)
  kRejectedDuplicate,    ///< same stamp as the newest sample
  kRejectedOutOfOrder,   ///< older than the newest sample
};

/// "accepted", "non-finite", "out of range", "duplicate stamp", "out of order".
const char* ToString(PushResult result);

/// How At() answered.
enum class PoseStatus {
  kInterpolated,    ///< between two samples (or exactly on one)
  kExtrapolated,    ///< past the newest sample, within the horizon
  kStale,           ///< past the newest sample by more than the horizon: no pose
  kBeforeHistory,   ///< before the oldest sample kept: no pose
  kEmpty,           ///< no sample yet: no pose
};

const char* ToString(PoseStatus status);

struct PoseLookup {
  PoseStatus status = PoseStatus::kEmpty;
  /// Set for kInterpolated and kExtrapolated only; its t_ns is the queried time.
  std::optional<PoseSample> pose;
  /// Query time minus the newest sample's stamp, ns (negative inside the history; 0 if empty).
  std::int64_t age_ns = 0;
};

struct PoseBufferStats {
  std::size_t accepted = 0;
  std::size_t rejected_non_finite = 0;
  std::size_t rejected_out_of_range = 0;
  std::size_t rejected_duplicate = 0;
  std::size_t rejected_out_of_order = 0;
  std::size_t stale_queries = 0;  ///< At() calls answered kStale
};

class PoseBuffer {
 public:
  /// Unit quaternions are accepted within this of length 1 (and renormalised): messages carry
  /// doubles that went through float or text on some paths; anything farther is not a rotation.
  static constexpr double kQuaternionNormTolerance = 1e-3;

  /// @throws std::invalid_argument from config.Validate().
  explicit PoseBuffer(PoseBufferConfig config = {});

  /// Stores @p sample if it is finite and newer than the newest one; otherwise counts and
  /// drops it. Trims the history to the configured age and size.
  PushResult Push(const PoseSample& sample);

  /// The pose at @p t_ns (see the file comment). Counts stale answers.
  PoseLookup At(std::int64_t t_ns);

  /// X_virtual_base of At(@p t_ns), nullopt where At gives no pose.
  std::optional<Eigen::Isometry3d> X_virtual_base_at(std::int64_t t_ns);
  /// The newest sample, nullopt if none.
  std::optional<PoseSample> Newest() const;

  std::size_t size() const;
  PoseBufferStats stats() const;
  const PoseBufferConfig& config() const { return config_; }

 private:
  PoseBufferConfig config_;
  mutable std::mutex mutex_;        // guards samples_ and stats_
  std::deque<PoseSample> samples_;  // strictly increasing t_ns
  PoseBufferStats stats_;
};

/// The sample interpolated between @p a and @p b at @p t_ns (a.t_ns < b.t_ns; t in [a, b]):
/// linear position and twist, slerp rotation.
PoseSample Interpolate(const PoseSample& a, const PoseSample& b, std::int64_t t_ns);

/// @p sample moved to @p t_ns with its own constant twist (in V).
PoseSample Extrapolate(const PoseSample& sample, std::int64_t t_ns);

}  // namespace svr::virtual_world
