#pragma once

// The privileged expert driver: it stands in for the paper's human expert when datasets are
// recorded in simulation (DESIGN.md "IL"). It sees the route, every obstacle and every light,
// and drives like a careful human would at LIMO scale:
//
//  - lateral: pure pursuit on the route path. The goal point lies L_d ahead along the path,
//    L_d = clamp(lookahead_base_m + lookahead_per_speed_s * v, lookahead_min_m, lookahead_max_m);
//    with alpha the goal's bearing from the heading, the path curvature is
//    kappa = 2 sin(alpha) / L_d and the bicycle relation (svr/vehicle/bicycle.h) gives the steer
//    angle delta = atan(kappa * L), sent as delta / max_steer_rad.
//  - longitudinal: the Intelligent Driver Model (Treiber, Hennecke, Helbing 2000),
//      a = a_max [1 - (v / v0)^4 - (s* / s)^2],  s* = s0 + v T + v (v - v_lead) / (2 sqrt(a_max b)),
//    towards v0 = the target speed (lowered in curves to keep lateral acceleration below
//    max_lateral_accel_m_s2) behind the nearest "lead": an obstacle in the corridor ahead,
//    one predicted to enter it soon (a cut-in) or to cross it (a red-light runner), a stop line
//    whose light is red (or yellow when the ego can stop comfortably), or the end of the route.
//  - the desired acceleration becomes throttle or brake by inverting the vehicle's
//    longitudinal model (VehicleParams: max_accel, max_brake_decel, rolling resistance, drag).

#include <map>
#include <string>

#include <Eigen/Core>

#include "svr/policy/policy.h"
#include "svr/scenario/route.h"
#include "svr/vehicle/bicycle.h"

namespace svr::policy {

struct ExpertConfig {
  // --- speed -----------------------------------------------------------------------------
  double target_speed_mps = 0.5;  ///< v0, cruise speed, > 0 (EgoSpec::target_speed_mps)
  /// Curve speed limit: v <= sqrt(a_lat / kappa) over the stopping distance ahead, m/s^2. 0.6
  /// keeps a LIMO at 0.5 m/s in a 0.6 m radius turn (0.42 m/s^2), well inside its tyres.
  double max_lateral_accel_m_s2 = 0.6;

  // --- pure pursuit ----------------------------------------------------------------------
  double lookahead_base_m = 0.25;       ///< L_d at standstill, m
  double lookahead_per_speed_s = 0.5;   ///< added per m/s of speed, s
  double lookahead_min_m = 0.25;        ///< about one LIMO length, m
  double lookahead_max_m = 0.8;

  // --- IDM -------------------------------------------------------------------------------
  double max_accel_m_s2 = 0.8;          ///< a_max, <= VehicleParams::max_accel_m_s2 - resistance
  double comfortable_decel_m_s2 = 1.0;  ///< b
  double min_gap_m = 0.2;               ///< s0, bumper to bumper at standstill, m
  double time_headway_s = 1.0;          ///< T
  /// The driver's own lateness, s: the gap to a closing lead is taken as what is left after
  /// this long at the current closing speed, since the command acts on an older picture of the
  /// world and later than it was decided (over DDS on a loaded machine, 0.1 to 0.3 s).
  double reaction_time_s = 0.3;

  // --- what counts as ahead ----------------------------------------------------------------
  /// Obstacles and stop lines are looked for this far ahead of the front bumper, m.
  double sensing_range_m = 4.0;
  /// Half width of the corridor along the path: half the ego's width plus this margin, m.
  double corridor_margin_m = 0.08;
  /// Obstacles are predicted this far, in steps of prediction_step_s, s, with constant
  /// acceleration: their velocity change since the previous decision, at most
  /// max_predicted_accel_m_s2 (0: constant velocity). A car moving off at a red is seen
  /// coming before it is fast.
  double prediction_horizon_s = 1.5;
  double prediction_step_s = 0.1;
  double max_predicted_accel_m_s2 = 2.0;
  /// A predicted corridor entry counts when the ego, at its current speed, would be within this
  /// of the obstacle's near edge by then (or past it), m.
  double conflict_buffer_m = 0.3;

  // --- lights --------------------------------------------------------------------------------
  /// Front bumper stops this far before a stop line, m.
  double stop_line_margin_m = 0.05;

  /// Distance before a junction's manoeuvre at which its command is given, m (about 3 s at
  /// 0.5 m/s, so a learned policy sees the command before the turn).
  double announce_distance_m = 1.5;

  /// Brake held at standstill when it should stay stopped, [0, 1].
  double hold_brake = 0.5;

  /// Checks every field (finite, in range, max_accel achievable by @p params).
  /// @throws std::invalid_argument naming the field and its value.
  void Validate(const vehicle::VehicleParams& params) const;
};

/// The longitudinal command that makes the vehicle model of @p params accelerate at
/// @p accel_m_s2 at speed @p speed_mps: throttle when the acceleration needs more than the
/// resistances, otherwise brake for the rest (at standstill with accel <= 0, @p hold_brake).
/// Throttle and brake are clamped to [0, 1]; at most one is non-zero.
vehicle::ActuatorCommand LongitudinalCommand(const vehicle::VehicleParams& params, double speed_mps,
                                             double accel_m_s2, double hold_brake);

/// Pure-pursuit steering towards the path point @p lookahead_m ahead of the rear axle's
/// projection at @p s_m; returns the normalised steer in [-1, 1].
double PurePursuitSteer(const scenario::Route& route, const vehicle::VehicleParams& params,
                        const world::Pose2& ego, double s_m, double lookahead_m);

/// The privileged expert. Keeps a route tracker between calls; deterministic.
class ExpertDriver : public Policy {
 public:
  /// @throws std::invalid_argument if config.Validate(params) or params.Validate() does.
  ExpertDriver(scenario::Route route, const vehicle::VehicleParams& params, const ExpertConfig& config = {});

  DriveDecision Decide(const PolicyInput& input) override;
  std::string name() const override { return "expert"; }
  bool privileged() const override { return true; }

  /// Route s of the rear axle at the last decision, m.
  double s() const { return s_; }
  const scenario::Route& route() const { return route_; }
  const ExpertConfig& config() const { return config_; }

 private:
  struct SeenObstacle {
    double time_s = 0;
    Eigen::Vector2d velocity_W = Eigen::Vector2d::Zero();
  };
  /// Each obstacle's acceleration from its velocity at the previous decision (zero when new).
  std::map<std::string, Eigen::Vector2d> TrackAccelerations(const PolicyInput& input);

  scenario::Route route_;
  vehicle::VehicleParams params_;
  ExpertConfig config_;
  double s_ = 0;
  bool started_ = false;
  std::map<std::string, SeenObstacle> seen_;  ///< obstacles of the previous decision, by id
};

/// A blind cruise: pure pursuit on the route at a constant target speed, ignoring obstacles
/// and lights (it only stops at the end of an open route). The baseline that shows a scenario
/// is dangerous: driven blind, the cut-in must end in a collision.
class CruiseDriver : public Policy {
 public:
  /// @throws std::invalid_argument as ExpertDriver.
  CruiseDriver(scenario::Route route, const vehicle::VehicleParams& params, const ExpertConfig& config = {});

  DriveDecision Decide(const PolicyInput& input) override;
  std::string name() const override { return "cruise"; }
  bool privileged() const override { return false; }

 private:
  scenario::Route route_;
  vehicle::VehicleParams params_;
  ExpertConfig config_;
  double s_ = 0;
  bool started_ = false;
};

}  // namespace svr::policy
