#include "svr/eval/policy_evaluation.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "svr/base/hash.h"
#include "svr/eval/camera_pipeline.h"
#include "svr/eval/closed_loop.h"
#include "svr/scenario/scenario.h"
#include "svr/world/world_loader.h"

namespace svr::eval {
namespace {

void Require(bool ok, const std::string& field, const std::string& rule, double value) {
  if (ok) return;
  std::ostringstream os;
  os << "EvaluationProtocol." << field << " must be " << rule << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

EvaluationRun RunOnce(const std::string& path, EvaluationRun::Kind kind, int index, std::uint64_t seed,
                      const EvaluationProtocol& protocol, const DriverFactory& make_driver) {
  LoopConfig config = LoopConfig::CameraDrive(path, protocol.camera_rate_hz, protocol.rest_s, protocol.max_run_s);
  const ScenarioVariation variation = protocol.variation;
  const std::uint64_t scenario_seed = DeriveSeed(seed, 2);
  const bool physical = protocol.physical_obstacles;
  config.edit_scenario = [=](scenario::Scenario& s) {
    VaryScenario(s, variation, scenario_seed);
    if (physical) scenario::MakeAgentsPhysical(s);
  };

  // The driver is built from the varied scenario: the same edit, applied to a copy.
  std::unique_ptr<policy::Policy> driver;
  if (make_driver) {
    const world::World twin = world::LoadWorld(scenario::ScenarioWorldPaths(path).first);
    scenario::Scenario varied = scenario::LoadScenario(path, twin);
    config.edit_scenario(varied);
    const scenario::Route route(twin, varied.ego.route, varied.ego.start);
    policy::PolicyContext context;
    context.route = &route;
    context.target_speed_mps = varied.ego.target_speed_mps;
    driver = make_driver(context);
  }
  ClosedLoop loop(config, std::move(driver));

  CameraPipelineConfig camera;
  if (protocol.view == DriverView::kAr) camera.synthesis = synthesis::WithSvrRegistration();
  const bool learned = !loop.policy().privileged();
  CameraPipeline pipeline(loop, camera, [&](const CameraSample& sample) {
    if (!learned) return;
    if (protocol.view == DriverView::kReal) {
      loop.SetCameraImage(sample.real.rgb, sample.stamp_ns);
    } else if (sample.ar) {
      loop.SetCameraImage(sample.ar->ar_rgb, sample.stamp_ns);
    }
  });

  EvaluationRun run;
  run.kind = kind;
  run.scenario = loop.scenario().name;
  run.run = index;
  run.seed = seed;
  std::size_t exits_handled = 0, missed_handled = 0, static_hits_handled = 0;
  const scenario::Route& route = loop.route();
  double next_trace_s = 0;
  // A row where an intervention or missed turn picks the ego up (placed); the row after it,
  // one step later, shows where it was set down.
  auto trace = [&](bool placed) {
    const vehicle::VehicleState ego = loop.ego_in_twin();
    const policy::DriveDecision& applied = loop.decision();
    run.trace.push_back({loop.time_s(), ego.x, ego.y, ego.yaw, ego.speed, loop.monitor().progress().progress_m(),
                         static_cast<int>(loop.route_progress().command()), applied.actuators.steer,
                         applied.actuators.throttle, applied.actuators.brake, placed});
  };
  bool set_down = false;  // the ego was just put back: trace its new pose after the next step
  while (loop.Step(&pipeline)) {
    const scenario::EpisodeMonitor& monitor = loop.monitor();
    if (!loop.resting() && (loop.time_s() >= next_trace_s || set_down)) {
      trace(false);
      next_trace_s = loop.time_s() + protocol.trace_period_s;
      set_down = false;
    }
    // A missed turn: put through the junction, onto the route's lane after it.
    const auto& missed = monitor.progress().missed_turns();
    if (missed.size() > missed_handled) {
      missed_handled = missed.size();
      ++run.missed_turns;
      const double s = monitor.progress().s();
      double target = s;
      for (const scenario::Junction& junction : route.junctions()) {
        if (junction.intersection == missed.back().junction) {
          target = junction.s_end_m + protocol.intervention_advance_m;
          break;
        }
      }
      trace(true);
      loop.PlaceEgoOnRoute(target);
      set_down = true;
      exits_handled = monitor.road_exits().size();  // leaving the road while missing it is the same event
      continue;
    }
    // Off the road, or into a building, a wall or a parked car (where the physical world holds
    // it): put back on its lane a little further along, standing. The paper's safety driver
    // takes over in both cases.
    const std::size_t static_hits = static_cast<std::size_t>(std::count_if(
        monitor.collisions().begin(), monitor.collisions().end(),
        [](const scenario::CollisionRecord& c) { return !c.with_agent; }));
    if (monitor.road_exits().size() > exits_handled || static_hits > static_hits_handled) {
      exits_handled = monitor.road_exits().size();
      static_hits_handled = static_hits;
      ++run.interventions;
      trace(true);
      loop.PlaceEgoOnRoute(monitor.progress().s() + protocol.intervention_advance_m);
      set_down = true;
    }
  }
  const scenario::EpisodeMonitor& monitor = loop.monitor();
  run.junctions = static_cast<int>(monitor.progress().junctions_passed());
  run.collisions = static_cast<int>(monitor.collisions().size());
  run.agent_collision = std::any_of(monitor.collisions().begin(), monitor.collisions().end(),
                                    [](const scenario::CollisionRecord& c) { return c.with_agent; });
  run.progress_m = monitor.progress().progress_m();
  run.drive_s = std::max(0.0, loop.time_s() - protocol.rest_s);
  run.min_ttc_s = monitor.min_ttc_s();
  run.success = !run.agent_collision && run.progress_m >= protocol.min_progress_m;
  return run;
}

}  // namespace

void EvaluationProtocol::Validate() const {
  Require(route_runs >= 0 && route_runs <= 1000, "route_runs", "in [0, 1000]", route_runs);
  Require(scenario_runs >= 0 && scenario_runs <= 1000, "scenario_runs", "in [0, 1000]", scenario_runs);
  Require((!routes.empty() && route_runs > 0) || (!scenarios.empty() && scenario_runs > 0), "routes and scenarios",
          "at least one run", 0);
  Require(std::isfinite(camera_rate_hz) && camera_rate_hz > 0 && camera_rate_hz <= 30, "camera_rate_hz", "in (0, 30] Hz",
          camera_rate_hz);
  Require(std::isfinite(rest_s) && rest_s >= 0 && rest_s <= 10, "rest_s", "in [0, 10] s", rest_s);
  Require(std::isfinite(max_run_s) && max_run_s >= 0 && max_run_s <= 3600, "max_run_s", "in [0, 3600] s", max_run_s);
  Require(std::isfinite(min_progress_m) && min_progress_m >= 0 && min_progress_m <= 100, "min_progress_m",
          "in [0, 100] m", min_progress_m);
  Require(std::isfinite(trace_period_s) && trace_period_s >= 0.05 && trace_period_s <= 10, "trace_period_s",
          "in [0.05, 10] s", trace_period_s);
  Require(std::isfinite(intervention_advance_m) && intervention_advance_m >= 0 && intervention_advance_m <= 5,
          "intervention_advance_m", "in [0, 5] m", intervention_advance_m);
  variation.Validate();
}

double DriverEvaluation::InterventionsPerRoute() const {
  int runs_n = 0, interventions = 0;
  for (const EvaluationRun& r : runs) {
    if (r.kind != EvaluationRun::Kind::kRoute) continue;
    ++runs_n;
    interventions += r.interventions;
  }
  return runs_n > 0 ? static_cast<double>(interventions) / runs_n : std::numeric_limits<double>::quiet_NaN();
}

double DriverEvaluation::MissedTurnRate() const {
  int junctions = 0, missed = 0;
  for (const EvaluationRun& r : runs) {
    if (r.kind != EvaluationRun::Kind::kRoute) continue;
    junctions += r.junctions;
    missed += r.missed_turns;
  }
  return junctions > 0 ? static_cast<double>(missed) / junctions : std::numeric_limits<double>::quiet_NaN();
}

double DriverEvaluation::SuccessRate(const std::string& name) const {
  int runs_n = 0, successes = 0;
  for (const EvaluationRun& r : runs) {
    if (r.kind != EvaluationRun::Kind::kScenario || r.scenario != name) continue;
    ++runs_n;
    successes += r.success ? 1 : 0;
  }
  return runs_n > 0 ? static_cast<double>(successes) / runs_n : std::numeric_limits<double>::quiet_NaN();
}

double DriverEvaluation::AverageSuccessRate() const {
  const std::vector<std::string> names = ScenarioNames();
  if (names.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (const std::string& name : names) sum += SuccessRate(name);
  return sum / static_cast<double>(names.size());
}

std::vector<std::string> DriverEvaluation::ScenarioNames() const {
  std::vector<std::string> names;
  for (const EvaluationRun& r : runs) {
    if (r.kind == EvaluationRun::Kind::kScenario && std::find(names.begin(), names.end(), r.scenario) == names.end()) {
      names.push_back(r.scenario);
    }
  }
  return names;
}

DriverEvaluation EvaluateDriver(const std::string& name, const EvaluationProtocol& protocol,
                                const DriverFactory& make_driver, const EvaluationProgress& progress) {
  protocol.Validate();
  const auto started = std::chrono::steady_clock::now();
  DriverEvaluation evaluation;
  evaluation.driver = name;
  const int total = static_cast<int>(protocol.routes.size()) * protocol.route_runs +
                    static_cast<int>(protocol.scenarios.size()) * protocol.scenario_runs;
  std::uint64_t k = 0;
  const auto run_all = [&](const std::vector<std::string>& paths, int runs, EvaluationRun::Kind kind) {
    for (const std::string& path : paths) {
      for (int i = 0; i < runs; ++i) {
        // The seed depends on the scenario file's name and the run, not on the driver or the
        // folder: every driver meets the same varied runs.
        const std::string file = std::filesystem::path(path).filename().string();
        const std::uint64_t seed = DeriveSeed(DeriveSeed(protocol.seed, Fnv1a64(file.data(), file.size())), static_cast<std::uint64_t>(i));
        evaluation.runs.push_back(RunOnce(path, kind, i, seed, protocol, make_driver));
        ++k;
        if (progress) progress(evaluation.runs.back(), static_cast<int>(k), total);
      }
    }
  };
  run_all(protocol.routes, protocol.route_runs, EvaluationRun::Kind::kRoute);
  run_all(protocol.scenarios, protocol.scenario_runs, EvaluationRun::Kind::kScenario);
  evaluation.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return evaluation;
}

}  // namespace svr::eval
