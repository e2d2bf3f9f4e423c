#include "svr/virtual_world/pose_buffer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::virtual_world {

Eigen::Isometry3d PoseSample::X_virtual_base() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q_virtual_base.normalized().toRotationMatrix();
  X.translation() = p_virtual_base;
  return X;
}

double PoseSample::Yaw() const {
  const Eigen::Vector3d x_axis = q_virtual_base.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x_axis.y(), x_axis.x());
}

PoseSample PoseSample::AtRest(std::int64_t t_ns, const Eigen::Isometry3d& X_virtual_base) {
  PoseSample s;
  s.t_ns = t_ns;
  s.p_virtual_base = X_virtual_base.translation();
  s.q_virtual_base = Eigen::Quaterniond(X_virtual_base.rotation());
  return s;
}

void PoseBufferConfig::Validate() const {
  if (extrapolation_horizon_ns < 0) {
    throw std::invalid_argument("PoseBufferConfig: extrapolation_horizon_ns must be >= 0, got " +
                                std::to_string(extrapolation_horizon_ns));
  }
  if (history_ns <= 0) {
    throw std::invalid_argument("PoseBufferConfig: history_ns must be > 0, got " + std::to_string(history_ns));
  }
  if (max_samples < 2) {
    throw std::invalid_argument("PoseBufferConfig: max_samples must be >= 2, got " + std::to_string(max_samples));
  }
}

const char* ToString(PoseStatus status) {
  switch (status) {
    case PoseStatus::kInterpolated: return "interpolated";
    case PoseStatus::kExtrapolated: return "extrapolated";
    case PoseStatus::kStale: return "stale";
    case PoseStatus::kBeforeHistory: return "before history";
    case PoseStatus::kEmpty: return "empty";
  }
  return "unknown";
}

namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

PoseSample Interpolate(const PoseSample& a, const PoseSample& b, std::int64_t t_ns) {
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  PoseSample s;
  s.t_ns = t_ns;
  s.p_virtual_base = a.p_virtual_base + alpha * (b.p_virtual_base - a.p_virtual_base);
  s.q_virtual_base = a.q_virtual_base.slerp(alpha, b.q_virtual_base).normalized();
  s.v_virtual_base = a.v_virtual_base + alpha * (b.v_virtual_base - a.v_virtual_base);
  s.w_virtual_base = a.w_virtual_base + alpha * (b.w_virtual_base - a.w_virtual_base);
  return s;
}

PoseSample Extrapolate(const PoseSample& sample, std::int64_t t_ns) {
  const double dt = static_cast<double>(t_ns - sample.t_ns) * 1e-9;
  PoseSample s = sample;
  s.t_ns = t_ns;
  s.p_virtual_base += sample.v_virtual_base * dt;
  // The angular velocity is in V, so the increment multiplies from the left: R(t) = exp([w] dt) R.
  const Eigen::Vector3d rotation_vector = sample.w_virtual_base * dt;
  const double angle = rotation_vector.norm();
  if (angle > 0) {
    const Eigen::Quaterniond increment(Eigen::AngleAxisd(angle, rotation_vector / angle));
    s.q_virtual_base = (increment * sample.q_virtual_base).normalized();
  }
  return s;
}

const char* ToString(PushResult result) {
  switch (result) {
    case PushResult::kAccepted: return "accepted";
    case PushResult::kRejectedNonFinite: return "non-finite";
    case PushResult::kRejectedOutOfRange: return "out of range";
    case PushResult::kRejectedDuplicate: return "duplicate stamp";
    case PushResult::kRejectedOutOfOrder: return "out of order";
  }
  return "?";
}

PoseBuffer::PoseBuffer(PoseBufferConfig config) : config_(config) { config_.Validate(); }

PushResult PoseBuffer::Push(const PoseSample& sample) {
  std::lock_guard<std::mutex> lock(mutex_);
  const double q_norm = sample.q_virtual_base.norm();
  if (!Finite(sample.p_virtual_base) || !Finite(sample.v_virtual_base) || !Finite(sample.w_virtual_base) ||
      !sample.q_virtual_base.coeffs().allFinite() || !(std::abs(q_norm - 1.0) <= kQuaternionNormTolerance)) {
    ++stats_.rejected_non_finite;
    return PushResult::kRejectedNonFinite;
  }
  if (!WithinPoseBounds(sample.p_virtual_base, sample.v_virtual_base, sample.w_virtual_base)) {
    ++stats_.rejected_out_of_range;
    return PushResult::kRejectedOutOfRange;
  }
  if (!samples_.empty()) {
    const std::int64_t newest = samples_.back().t_ns;
    if (sample.t_ns == newest) {
      ++stats_.rejected_duplicate;
      return PushResult::kRejectedDuplicate;
    }
    if (sample.t_ns < newest) {
      ++stats_.rejected_out_of_order;
      return PushResult::kRejectedOutOfOrder;
    }
  }
  PoseSample stored = sample;
  stored.q_virtual_base.normalize();
  samples_.push_back(stored);
  ++stats_.accepted;
  while (samples_.size() > config_.max_samples ||
         (samples_.size() > 1 && sample.t_ns - samples_.front().t_ns > config_.history_ns)) {
    samples_.pop_front();
  }
  return PushResult::kAccepted;
}

PoseLookup PoseBuffer::At(std::int64_t t_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  PoseLookup lookup;
  if (samples_.empty()) return lookup;
  const PoseSample& newest = samples_.back();
  lookup.age_ns = t_ns - newest.t_ns;
  if (t_ns > newest.t_ns) {
    if (lookup.age_ns > config_.extrapolation_horizon_ns) {
      lookup.status = PoseStatus::kStale;
      ++stats_.stale_queries;
      return lookup;
    }
    lookup.status = PoseStatus::kExtrapolated;
    lookup.pose = Extrapolate(newest, t_ns);
    return lookup;
  }
  if (t_ns < samples_.front().t_ns) {
    lookup.status = PoseStatus::kBeforeHistory;
    return lookup;
  }
  // First sample with a stamp >= t: the bracket is [it - 1, it].
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), t_ns,
                                   [](const PoseSample& s, std::int64_t t) { return s.t_ns < t; });
  lookup.status = PoseStatus::kInterpolated;
  if (it->t_ns == t_ns) {
    lookup.pose = *it;
  } else {
    lookup.pose = Interpolate(*(it - 1), *it, t_ns);
  }
  return lookup;
}

std::optional<Eigen::Isometry3d> PoseBuffer::X_virtual_base_at(std::int64_t t_ns) {
  const PoseLookup lookup = At(t_ns);
  if (!lookup.pose) return std::nullopt;
  return lookup.pose->X_virtual_base();
}

std::optional<PoseSample> PoseBuffer::Newest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty()) return std::nullopt;
  return samples_.back();
}

std::size_t PoseBuffer::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return samples_.size();
}

PoseBufferStats PoseBuffer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace svr::virtual_world
