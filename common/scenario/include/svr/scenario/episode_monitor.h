#pragma once

// What happened in one driving episode, for the paper's Table II (DESIGN.md "Evaluation"):
// interventions (the ego left the paved area), missed turns, collisions with the time to
// collision seen before each, distance driven and route progress. Pure data, no DDS: the
// virtual world service feeds it the same way the closed-loop tests do.

#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/scenario/route.h"
#include "svr/scenario/scenario_runner.h"
#include "svr/vehicle/bicycle.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/world.h"

namespace svr::scenario {

/// The paved area of a world: the union of every road (the quads between the mitred left
/// and right edges of each segment, world/road_geometry.h) and every intersection square.
class PavedArea {
 public:
  explicit PavedArea(const world::World& world);
  /// Distance from @p p_W to the paved area, m; 0 on it.
  double OutsideDistance(const Eigen::Vector2d& p_W) const;

 private:
  std::vector<std::array<Eigen::Vector2d, 4>> quads_;  // convex, counter-clockwise
};

struct EpisodeMonitorConfig {
  /// A footprint corner this far off the paving or less still counts as on it, m. 2 cm covers
  /// the rounding of mitred road edges against the rendered mat and a wheel brushing the edge
  /// line; it is below the 5 cm between the road edge and the curbs of mocam_city, so an ego
  /// that would touch a curb is always counted.
  double road_exit_tolerance_m = 0.02;
  RouteProgressConfig progress;
  /// A collision the twin reported (ScenarioRunner, at the control rate) and a contact the
  /// physical world reported (PhysicalContact, at the physics rate) with the same object are
  /// one collision if they began at most this far apart, s. Covers the control period by
  /// which physical agents lag their twin poses and, for static objects, a perturbation's
  /// cm-level position error crossed at the ego's 0.5 m/s (0.1 s), with margin.
  double same_contact_window_s = 0.5;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// A collision of the ego (with an agent or a static object).
struct CollisionRecord {
  double time_s = 0;
  std::string other;  ///< agent id or static object id
  bool with_agent = false;
  /// Smallest time to collision with that agent seen before the contact, s (+inf for static
  /// objects or an agent that was never closing).
  double min_ttc_before_s = std::numeric_limits<double>::infinity();
  double ego_speed_mps = 0;  ///< at contact
  /// Judged by the physical world (a PhysicalContact), not by the twin's runner.
  bool physical = false;
};

/// A contact the physical world reported (sim::PhysicalSim's ContactEvent), in the monitor's
/// time (the runner's clock). Physical agents and the physical world's static objects.
struct PhysicalContact {
  double time_s = 0;
  std::string other;         ///< a static object id of the physical world or a physical agent id
  double ego_speed_mps = 0;  ///< just before the contact (the physical world may stop the ego)
};

/// One excursion of the ego's footprint off the paved area (an "intervention").
struct RoadExit {
  double start_s = 0;       ///< time it began, s
  double end_s = -1;        ///< time it ended, s (-1 while it lasts)
  Eigen::Vector2d where_W = Eigen::Vector2d::Zero();  ///< rear-axle position when it began
  double max_outside_m = 0; ///< farthest a corner got off the paving
};

/// Per agent: the closest it came.
struct AgentRecord {
  double min_gap_m = std::numeric_limits<double>::infinity();  ///< footprint to footprint
  double min_ttc_s = std::numeric_limits<double>::infinity();
  /// Smallest gap / ego speed while the agent was ahead in the ego's path (LeadsEgo) and the
  /// ego moved faster than kMinTimeGapSpeedMps, s: the headway a driver keeps.
  double min_time_gap_s = std::numeric_limits<double>::infinity();
};

/// Below this ego speed a headway is not defined (standing behind a car is no risk), m/s.
inline constexpr double kMinTimeGapSpeedMps = 0.05;

/// Whether @p agent is ahead of @p ego in its path: its centre in front of the ego's rear axle
/// and its footprint overlapping the ego's width across the ego's heading.
bool LeadsEgo(const AgentState& agent, const vehicle::VehicleState& ego, const vehicle::VehicleParams& params);

/// The verdict of an episode.
struct EpisodeOutcome {
  bool passed = false;  ///< no collision, no road exit, no missed turn, progressed enough
  double duration_s = 0;
  double distance_m = 0;   ///< driven, along the rear axle's trajectory
  double progress_m = 0;   ///< along the route
  int collisions = 0;           ///< twin and physical world together (a contact seen by both once)
  int physical_collisions = 0;  ///< of those, reported by the physical world first
  int road_exits = 0;
  int missed_turns = 0;
  double min_ttc_s = std::numeric_limits<double>::infinity();
  double min_gap_m = std::numeric_limits<double>::infinity();
  double min_time_gap_s = std::numeric_limits<double>::infinity();  ///< AgentRecord::min_time_gap_s
  /// Why it failed ("collision with cutter at 10.7 s; ..."), "" if passed.
  std::string reason;
};

/// Watches an episode step by step. Keeps a reference to the world: it must outlive the monitor.
class EpisodeMonitor {
 public:
  /// @throws std::invalid_argument if config.Validate() or params.Validate() does.
  EpisodeMonitor(const world::World& world, Route route, const vehicle::VehicleParams& params,
                 const EpisodeMonitorConfig& config = {});

  /// One step: the ego's state at time @p t_s and what the runner reports for the same time.
  void Update(double t_s, const vehicle::VehicleState& ego, const ScenarioRunner& runner);
  /// The same from plain data: the agents and every collision so far (ScenarioRunner's lists).
  void Update(double t_s, const vehicle::VehicleState& ego, const std::vector<AgentState>& agents,
              const std::vector<Collision>& collisions);
  /// Every contact the physical world reported so far (call after Update for the same step).
  /// Each new one is a collision unless the twin reported a collision with the same object
  /// within config.same_contact_window_s (and a later twin collision is dropped likewise):
  /// a physical agent is judged in both worlds, and the twin's view of a physical contact
  /// misses it when the physical world stops the ego just short of the overlap.
  void UpdatePhysicalContacts(const std::vector<PhysicalContact>& contacts);

  /// The ego was carried to route arc length @p s_m (RouteProgress::Relocate).
  void RelocateEgo(double s_m) { progress_.Relocate(s_m); }

  double distance_m() const { return distance_m_; }
  const RouteProgress& progress() const { return progress_; }
  const std::vector<CollisionRecord>& collisions() const { return collisions_; }
  const std::vector<RoadExit>& road_exits() const { return road_exits_; }
  const std::map<std::string, AgentRecord>& agents() const { return agents_; }
  double min_ttc_s() const { return min_ttc_s_; }
  double min_gap_m() const { return min_gap_m_; }
  double min_time_gap_s() const { return min_time_gap_s_; }
  /// How far the footprint is off the paving now, m (0 on it).
  double outside_m() const { return outside_m_; }

  /// The verdict; passing needs at least @p min_progress_m of route progress.
  EpisodeOutcome Outcome(double min_progress_m) const;

 private:
  const world::World& world_;
  vehicle::VehicleParams params_;
  EpisodeMonitorConfig config_;
  PavedArea paved_;
  RouteProgress progress_;
  bool started_ = false;
  double start_t_ = 0;
  double last_t_ = 0;
  Eigen::Vector2d last_p_ = Eigen::Vector2d::Zero();
  double distance_m_ = 0;
  std::size_t collisions_seen_ = 0;
  std::size_t contacts_seen_ = 0;
  // Whether a collision with @p other from the other judge than @p physical is already counted
  // within the same-contact window of @p time_s.
  bool SeenByOtherJudge(const std::string& other, double time_s, bool physical) const;
  std::vector<CollisionRecord> collisions_;
  std::vector<RoadExit> road_exits_;
  bool outside_ = false;
  double outside_m_ = 0;
  std::map<std::string, AgentRecord> agents_;
  double min_ttc_s_ = std::numeric_limits<double>::infinity();
  double min_gap_m_ = std::numeric_limits<double>::infinity();
  double min_time_gap_s_ = std::numeric_limits<double>::infinity();
};

}  // namespace svr::scenario
