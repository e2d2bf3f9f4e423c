#pragma once

// The paper's closed-loop protocol for a driver (Experiment 3, Table II), in the loop harness:
//   - routes: each target route with turns driven route_runs times (the paper: two routes,
//     6 runs each), counting interventions (the ego left the road or hit a static object such
//     as a building, where the physical world would hold it: it is put back on its lane,
//     stopped, and drives on) and missed turns (it left the route at a junction: it is
//     put through the junction, on the route's lane after it, and drives on);
//   - scenarios: cut-in, car-following and running the red light, scenario_runs times each
//     (the paper: 10), the obstacle driven by the scenario script; a run succeeds when the ego
//     touches no agent and gets on with its route (min_progress_m: standing still is no
//     success). Interventions and missed turns are counted there too.
// Every run varies its scenario with its own seed (VaryScenario), so runs differ in timing,
// speeds and starts as the paper's human challenger's runs do. The driver sees the physical
// world's camera (the paper's test) or the AR image (CameraPipeline with NC + MAAF), fed to it
// through ClosedLoop::SetCameraImage; a privileged driver (the expert) sees the truth.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "svr/eval/data_variation.h"
#include "svr/policy/policy.h"

namespace svr::eval {

/// What the learned driver's camera shows.
enum class DriverView : std::uint8_t {
  kReal,  ///< the physical world's camera (the paper's test)
  kAr,    ///< the AR image: the twin's agents composited with NC + MAAF
};

struct EvaluationProtocol {
  std::vector<std::string> routes;     ///< scenario files of the target routes
  int route_runs = 6;                  ///< >= 0 runs per route
  std::vector<std::string> scenarios;  ///< scenario files of the adversarial scenarios
  int scenario_runs = 10;              ///< >= 0 runs per scenario
  std::uint64_t seed = 1;
  ScenarioVariation variation;
  DriverView view = DriverView::kReal;
  /// The scenarios' agents in the physical world (scenario::MakeAgentsPhysical): seen by the
  /// real camera, looking unlike the virtual agents a network trained on, as the paper's
  /// human-driven LIMO; false: virtual, seen only in the AR image.
  bool physical_obstacles = true;
  double camera_rate_hz = 10;  ///< the camera the driver sees, (0, 30] Hz
  double rest_s = 0.5;         ///< the robot stands braked first, [0, 10]
  double max_run_s = 0;        ///< a run's drive, s; 0 = the scenario's duration
  /// A scenario run succeeds when the ego touches no agent and gets at least this far along
  /// its route, m in [0, 100]: standing still avoids every collision and is no success. The
  /// expert makes 6-7 m in each shipped scenario (eval_closed_loop_test).
  double min_progress_m = 3.0;
  /// An intervention puts the ego this far further along its lane than where it left the
  /// road, m in [0, 5] (it would otherwise leave it again at once).
  double intervention_advance_m = 0.2;
  /// Period of EvaluationRun::trace, s in [0.05, 10].
  double trace_period_s = 0.5;

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// Where a run's ego was and what it did, sampled every EvaluationProtocol::trace_period_s.
struct RunTracePoint {
  double t_s = 0;  ///< loop time
  double x_m = 0, y_m = 0, yaw_rad = 0;  ///< rear axle in the twin's world frame
  double speed_mps = 0;
  double progress_m = 0;  ///< along the route (EpisodeMonitor)
  int command = 0;        ///< HighLevelCommand the driver got
  double steer = 0, throttle = 0, brake = 0;  ///< what the vehicle received
  /// An intervention or missed turn picked the ego up here; the next point, one control
  /// period later, is where it was set down (on the route, standing).
  bool placed = false;
};

/// One run of a driver.
struct EvaluationRun {
  enum class Kind : std::uint8_t { kRoute, kScenario };
  Kind kind = Kind::kRoute;
  std::string scenario;  ///< its name
  int run = 0;           ///< 0, 1, ... of this scenario
  std::uint64_t seed = 0;
  int interventions = 0;
  int missed_turns = 0;
  int junctions = 0;             ///< junctions of the route the ego reached (passed or missed)
  bool agent_collision = false;  ///< it touched an agent (a scenario run fails)
  bool success = false;          ///< no agent collision and min_progress_m made
  int collisions = 0;            ///< with agents and static objects
  double progress_m = 0;         ///< along the route
  double drive_s = 0;            ///< loop time driven (rest excluded)
  double min_ttc_s = 0;          ///< smallest time to collision with an agent (inf: never closing)
  std::vector<RunTracePoint> trace;
};

struct DriverEvaluation {
  std::string driver;
  std::vector<EvaluationRun> runs;
  double elapsed_s = 0;  ///< wall time

  /// Interventions per route run (the paper's "# intervention"); route runs only.
  double InterventionsPerRoute() const;
  /// Missed turns over junctions reached, in route runs (the paper's "# missed-turn").
  double MissedTurnRate() const;
  /// Successful runs of scenario @p name over its runs; NaN without runs.
  double SuccessRate(const std::string& name) const;
  /// The mean of SuccessRate over the scenarios run.
  double AverageSuccessRate() const;
  /// Names of the scenarios run, in the order first run.
  std::vector<std::string> ScenarioNames() const;
};

/// Builds the driver of one run from its varied scenario's context (route, vehicle, cruise
/// speed; policy::MakePolicy takes the same); nullptr: the loop's own expert.
using DriverFactory = std::function<std::unique_ptr<policy::Policy>(const policy::PolicyContext& context)>;

/// Called after each run with it and the number of runs done and in all.
using EvaluationProgress = std::function<void(const EvaluationRun& run, int done, int total)>;

/// Runs @p protocol with the drivers @p make_driver builds (see the file comment).
/// @throws std::invalid_argument from Validate(); svr::ConfigError from the loaders; what the
///   factory throws.
DriverEvaluation EvaluateDriver(const std::string& name, const EvaluationProtocol& protocol,
                                const DriverFactory& make_driver, const EvaluationProgress& progress = {});

}  // namespace svr::eval
