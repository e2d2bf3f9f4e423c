#pragma once

// Seeded variation for collecting training data in the loop harness (DESIGN.md "IL"; CIL
// collects over varied traffic and recovers from injected noise):
//   - VaryScenario: the scenario's timing, speeds and start positions jittered, so that one
//     shipped scenario gives many episodes (LoopConfig::edit_scenario);
//   - VaryAppearance: the physical world's look changed (material colours and pattern
//     contrast, sun and ambient light) through its perturbation, for the background-changed
//     samples of the "enhanced SVR" dataset (LoopConfig::edit_physical);
//   - TwinPoseError: a temporally correlated error of the pose the twin is rendered from,
//     standing in for colocation error and render latency (CameraPipeline::PoseSource), the
//     misalignment registration exists to remove.
// All deterministic for a seed.

#include <cstdint>
#include <memory>

#include <Eigen/Geometry>

#include "svr/base/time.h"
#include "svr/scenario/scenario.h"
#include "svr/world/perturbation.h"
#include "svr/world/world.h"

namespace svr::eval {

/// A seed for use @p b of something seeded with @p a (SplitMix64 of the pair): independent-
/// looking seeds for every episode, run and purpose from one user seed.
std::uint64_t DeriveSeed(std::uint64_t a, std::uint64_t b);

/// Relative jitters are uniform in [1 - j, 1 + j] x the value; offsets uniform in [0, max] m.
struct ScenarioVariation {
  double speed_jitter = 0.2;         ///< agents' initial and commanded speeds, [0, 0.9]
  double trigger_jitter = 0.2;       ///< event trigger times, distances and TTCs, [0, 0.9]
  double target_speed_jitter = 0.1;  ///< the ego's cruise speed, [0, 0.9]
  double ego_start_max_m = 0.3;      ///< the ego starts up to this far further along its lane, [0, 10]
  double agent_start_max_m = 0.3;    ///< lane agents start up to this far further along theirs, [0, 10]

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Jitters @p scenario in place (see ScenarioVariation); a scenario loaded and checked by
/// scenario::LoadScenario stays valid. Waypoint agents keep their paths, events their kinds.
void VaryScenario(scenario::Scenario& scenario, const ScenarioVariation& variation, std::uint64_t seed);

struct AppearanceVariation {
  double color_gain_jitter = 0.35;  ///< per material and channel, gain in [1 - j, 1 + j], [0, 1]
  double min_texture_contrast = 0.5;  ///< Perturbation::texture_contrast uniform in [min, max]
  double max_texture_contrast = 1.5;
  double min_sun_elevation_deg = 20;  ///< sun elevation uniform in [min, max], (0, 90]
  double max_sun_elevation_deg = 80;
  double min_ambient = 0.2;           ///< ambient light uniform in [min, max], [0, 1]
  double max_ambient = 0.6;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Adds to @p perturbation a colour override for every material of @p twin except the agents'
/// ("agent_*": they are the twin's, not the background), a texture contrast, a sun azimuth
/// (any) and elevation and an ambient level; the geometry and calibration offset stay.
void VaryAppearance(world::Perturbation& perturbation, const world::World& twin,
                    const AppearanceVariation& variation, std::uint64_t seed);

struct TwinPoseErrorConfig {
  double position_std_m = 0.03;  ///< stationary standard deviation of x and y each, >= 0
  double yaw_std_deg = 1.5;      ///< of the yaw, >= 0
  double correlation_s = 2.0;    ///< time constant of the Ornstein-Uhlenbeck process, > 0

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// X_virtual_base_true * E(t) with E an Ornstein-Uhlenbeck process in (x, y, yaw) of the
/// base frame, drawn from its stationary distribution at the first stamp. Stamps must not go
/// back; the same stamp gives the same pose (two chained pipelines see one error).
class TwinPoseError {
 public:
  TwinPoseError(const TwinPoseErrorConfig& config, std::uint64_t seed);
  ~TwinPoseError();
  TwinPoseError(TwinPoseError&&) noexcept;
  TwinPoseError& operator=(TwinPoseError&&) noexcept;

  /// @throws std::invalid_argument for a stamp before the previous one.
  Eigen::Isometry3d Apply(Nanoseconds stamp_ns, const Eigen::Isometry3d& X_virtual_base_true);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::eval
