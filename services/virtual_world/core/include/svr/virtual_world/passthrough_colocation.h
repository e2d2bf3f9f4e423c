#pragma once

// A stand-in for colocation that knows the answer: it takes the simulator's ground-truth
// poses of the base in the physical world and maps them into the virtual world through a
// configured calibration. A baseline for tests (the virtual world without colocation's
// errors) and for the "RTK-GPS-like" comparison (a good external fix, optionally degraded by
// noise, latency and a low rate).
//
// Frames: P the physical world frame (the sim's ground truth), V the virtual world frame, B
// the base. The calibration is X_virtual_physical (p_V = X_virtual_physical * p_P). The world
// engine states the truth the other way round, World::X_physical_virtual of the physical
// world (perturbation.h: p_P = X_physical_virtual * p_V), so an exact passthrough uses
// X_virtual_physical = physical_world.X_physical_virtual.inverse().
//
//   X_virtual_base = X_virtual_physical * X_physical_base
//   v_virtual      = R_virtual_physical * v_physical     (likewise the angular velocity)
//
// then, if configured, Gaussian noise on x, y and yaw (in V, independent per output) and a
// release latency. The noise comes from svr::vehicle::NormalSampler, so a seed reproduces it
// on any standard library.

#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/vehicle/normal_sampler.h"
#include "svr/virtual_world/pose_sample.h"

namespace svr::virtual_world {

/// A ground-truth pose from the sim, in the physical world frame P.
struct PhysicalPoseSample {
  std::int64_t t_ns = 0;  ///< measurement time, ns
  Eigen::Isometry3d X_physical_base = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_physical_base = Eigen::Vector3d::Zero();  ///< m/s, velocity of B's origin, in P
  Eigen::Vector3d w_physical_base = Eigen::Vector3d::Zero();  ///< rad/s, angular velocity of B, in P
};

struct PassthroughConfig {
  /// p_V = X_virtual_physical * p_P (see the file comment for where the truth comes from).
  Eigen::Isometry3d X_virtual_physical = Eigen::Isometry3d::Identity();
  /// Outputs per second, >= 0; 0 = one output per input sample. Decimation keeps the first
  /// input at or after each multiple of the period counted from the first input.
  double output_rate_hz = 0;
  double position_noise_sigma_m = 0;  ///< m, >= 0, std dev of x and y each (V)
  double yaw_noise_sigma_rad = 0;     ///< rad, >= 0, std dev of the yaw error (about V's z)
  /// Delay between a sample's measurement time and its release, ns, >= 0. Released samples
  /// keep their measurement stamp (as a real fix arrives late but stamped when it was taken).
  std::int64_t latency_ns = 0;
  std::uint64_t seed = 1;

  /// @throws std::invalid_argument naming the field and its value (also for a non-rigid or
  ///   non-finite X_virtual_physical).
  void Validate() const;
};

/// X_virtual_physical from a planar offset: translation (x, y) m and yaw rad about z.
Eigen::Isometry3d PlanarTransform(double x_m, double y_m, double yaw_rad);

class PassthroughColocation {
 public:
  /// @throws std::invalid_argument from config.Validate().
  explicit PassthroughColocation(PassthroughConfig config);

  /// Feeds one ground-truth sample and returns the virtual-frame poses released by it, in
  /// stamp order: with no latency at most the sample itself (if the rate lets it through);
  /// with latency those whose stamp + latency_ns <= @p sample.t_ns.
  /// @throws std::invalid_argument if @p sample.t_ns is not after the previous sample's.
  std::vector<PoseSample> Push(const PhysicalPoseSample& sample);

  /// The noise-free mapping of one sample (no rate, latency or noise applied).
  PoseSample Map(const PhysicalPoseSample& sample) const;

  const PassthroughConfig& config() const { return config_; }

 private:
  PassthroughConfig config_;
  vehicle::NormalSampler noise_;
  std::deque<PoseSample> pending_;  // decimated and mapped, waiting for their latency
  bool has_input_ = false;
  std::int64_t last_input_ns_ = 0;
  std::int64_t next_output_ns_ = 0;
  std::int64_t period_ns_ = 0;
};

}  // namespace svr::virtual_world
