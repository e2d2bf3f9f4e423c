#include "svr/virtual_world/passthrough_colocation.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::virtual_world {
namespace {

/// A rotation block is accepted as rigid when R^T R is within this of identity (Frobenius):
/// a matrix written with 9 significant digits in a YAML file is orthonormal to ~1e-9.
constexpr double kRigidTolerance = 1e-6;

[[noreturn]] void Invalid(const std::string& field, const std::string& requirement, double value) {
  throw std::invalid_argument("PassthroughConfig: " + field + " must be " + requirement + ", got " +
                              std::to_string(value));
}

}  // namespace

Eigen::Isometry3d PlanarTransform(double x_m, double y_m, double yaw_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x_m, y_m, 0);
  return X;
}

void PassthroughConfig::Validate() const {
  if (!(output_rate_hz >= 0) || !std::isfinite(output_rate_hz)) Invalid("output_rate_hz", ">= 0 and finite", output_rate_hz);
  if (!(position_noise_sigma_m >= 0) || !std::isfinite(position_noise_sigma_m)) {
    Invalid("position_noise_sigma_m", ">= 0", position_noise_sigma_m);
  }
  if (!(yaw_noise_sigma_rad >= 0) || !std::isfinite(yaw_noise_sigma_rad)) {
    Invalid("yaw_noise_sigma_rad", ">= 0", yaw_noise_sigma_rad);
  }
  if (latency_ns < 0) Invalid("latency_ns", ">= 0", static_cast<double>(latency_ns));
  if (!X_virtual_physical.matrix().allFinite()) {
    throw std::invalid_argument("PassthroughConfig: X_virtual_physical has a non-finite entry");
  }
  const Eigen::Matrix3d R = X_virtual_physical.linear();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (error > kRigidTolerance || R.determinant() < 0) {
    throw std::invalid_argument("PassthroughConfig: X_virtual_physical's rotation is not a proper rotation (|R^T R - I| = " +
                                std::to_string(error) + ", det = " + std::to_string(R.determinant()) + ")");
  }
}

PassthroughColocation::PassthroughColocation(PassthroughConfig config)
    : config_(std::move(config)), noise_(config_.seed) {
  config_.Validate();
  period_ns_ = config_.output_rate_hz > 0 ? static_cast<std::int64_t>(std::llround(1e9 / config_.output_rate_hz)) : 0;
}

PoseSample PassthroughColocation::Map(const PhysicalPoseSample& sample) const {
  const Eigen::Isometry3d X_virtual_base = config_.X_virtual_physical * sample.X_physical_base;
  const Eigen::Matrix3d R_virtual_physical = config_.X_virtual_physical.linear();
  PoseSample out;
  out.t_ns = sample.t_ns;
  out.p_virtual_base = X_virtual_base.translation();
  out.q_virtual_base = Eigen::Quaterniond(X_virtual_base.rotation()).normalized();
  out.v_virtual_base = R_virtual_physical * sample.v_physical_base;
  out.w_virtual_base = R_virtual_physical * sample.w_physical_base;
  return out;
}

std::vector<PoseSample> PassthroughColocation::Push(const PhysicalPoseSample& sample) {
  if (has_input_ && sample.t_ns <= last_input_ns_) {
    throw std::invalid_argument("PassthroughColocation::Push: sample time " + std::to_string(sample.t_ns) +
                                " ns is not after the previous sample's " + std::to_string(last_input_ns_) + " ns");
  }
  const bool first = !has_input_;
  has_input_ = true;
  last_input_ns_ = sample.t_ns;
  bool emit = true;
  if (period_ns_ > 0) {
    if (first) {
      next_output_ns_ = sample.t_ns;
    }
    emit = sample.t_ns >= next_output_ns_;
    if (emit) {
      // The next slot is the first multiple of the period (from the first input) after this
      // sample: a gap in the input skips the slots it missed instead of bursting.
      const std::int64_t slots = (sample.t_ns - next_output_ns_) / period_ns_ + 1;
      next_output_ns_ += slots * period_ns_;
    }
  }
  if (emit) {
    PoseSample out = Map(sample);
    if (config_.position_noise_sigma_m > 0) {
      out.p_virtual_base.x() += config_.position_noise_sigma_m * noise_.Normal();
      out.p_virtual_base.y() += config_.position_noise_sigma_m * noise_.Normal();
    }
    if (config_.yaw_noise_sigma_rad > 0) {
      const Eigen::Quaterniond yaw_error(
          Eigen::AngleAxisd(config_.yaw_noise_sigma_rad * noise_.Normal(), Eigen::Vector3d::UnitZ()));
      out.q_virtual_base = (yaw_error * out.q_virtual_base).normalized();
    }
    pending_.push_back(out);
  }
  std::vector<PoseSample> released;
  while (!pending_.empty() && pending_.front().t_ns + config_.latency_ns <= sample.t_ns) {
    released.push_back(pending_.front());
    pending_.pop_front();
  }
  return released;
}

}  // namespace svr::virtual_world
