#include "svr/virtual_world/scenario_summary.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "svr/base/time.h"

namespace svr::virtual_world {
namespace {

/// Significant digits of the summary's numbers: std::ostream's default, which the scripts
/// reading the file print as they find it.
constexpr int kSignificantDigits = 6;
/// min_time_to_collision_s is given to the microsecond (six decimals).
constexpr double kTimeToCollisionResolutionS = 1e-6;
/// Digits that print a value rounded to the microsecond exactly, up to 1e9 s.
constexpr int kMicrosecondValueDigits = 15;

constexpr const char* kNotFinishedMessage = "the scenario did not reach its end";

double RoundedToMicroseconds(double s) {
  return std::round(s / kTimeToCollisionResolutionS) * kTimeToCollisionResolutionS;
}

}  // namespace

std::string FormatSeconds(double s) {
  if (!std::isfinite(s)) return "none";
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << s << " s";
  return out.str();
}

std::string DescribeCollision(const CollisionEvent& contact) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << "collision of the ego with " << contact.other
      << " at t = " << contact.time_s << " s (min time-to-collision before it " << contact.min_ttc_before_s << " s)";
  return out.str();
}

std::string DescribeProgress(const ScenarioSession& session) {
  const ScenarioStatus& status = session.world().status();
  const scenario::EpisodeOutcome now = session.CurrentOutcome();
  std::ostringstream out;
  out << std::fixed << "scenario " << session.world().scenario().name << ": t = " << std::setw(5)
      << std::setprecision(1) << status.time_s << std::setw(0) << " / " << std::setprecision(0)
      << status.duration_s << " s, driven " << std::setprecision(2) << now.distance_m << " m, collisions "
      << now.collisions << ", road exits " << now.road_exits << ", min TTC " << FormatSeconds(now.min_ttc_s);
  return out.str();
}

std::string DescribeFinish(const std::string& scenario_name, const scenario::EpisodeOutcome& outcome) {
  std::string line = "scenario " + scenario_name + " finished: " + (outcome.passed ? "passed" : "FAILED");
  if (!outcome.reason.empty()) line += " (" + outcome.reason + ")";
  return line;
}

std::string ScenarioSummary::ToTable() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "| scenario | " << scenario << " (" << world << ") |\n|---|---|\n";
  out << "| outcome | " << (!finished ? "NOT FINISHED" : passed ? "passed" : "FAILED") << " |\n";
  if (!message.empty()) out << "| why | " << message << " |\n";
  out << "| scenario time | " << scenario_time_s << " s |\n";
  out << "| distance driven | " << distance_m << " m |\n";
  out << "| route progress | " << route_progress_m << " m |\n";
  out << "| collisions with virtual agents | " << collisions << " |\n";
  out << "| interventions (left the road) | " << road_exits << " |\n";
  out << "| missed turns | " << missed_turns << " (junctions passed: " << junctions_passed << ") |\n";
  out << "| min time-to-collision | " << FormatSeconds(min_time_to_collision_s) << " |\n";
  out << "| virtual lidar / camera renders | " << lidar_renders << " / " << camera_renders << " |\n";
  out << "| real frames not rendered (busy) | " << renders_skipped << " |\n";
  out << "| ticks/renders without a current ego pose | " << stale_poses << " |\n";
  return out.str();
}

std::string ScenarioSummary::ToYaml() const {
  YAML::Emitter out;
  out.SetDoublePrecision(kSignificantDigits);
  out << YAML::BeginMap;
  out << YAML::Key << "scenario" << YAML::Value << scenario;
  out << YAML::Key << "world" << YAML::Value << world;
  out << YAML::Key << "finished" << YAML::Value << finished;
  out << YAML::Key << "passed" << YAML::Value << passed;
  out << YAML::Key << "scenario_time_s" << YAML::Value << scenario_time_s;
  out << YAML::Key << "distance_m" << YAML::Value << distance_m;
  out << YAML::Key << "route_progress_m" << YAML::Value << route_progress_m;
  out << YAML::Key << "collisions" << YAML::Value << collisions;
  out << YAML::Key << "road_exits" << YAML::Value << road_exits;
  out << YAML::Key << "missed_turns" << YAML::Value << missed_turns;
  out << YAML::Key << "junctions_passed" << YAML::Value << junctions_passed;
  out << YAML::Key << "min_time_to_collision_s" << YAML::Value << YAML::DoublePrecision(kMicrosecondValueDigits)
      << RoundedToMicroseconds(min_time_to_collision_s);
  out << YAML::Key << "lidar_renders" << YAML::Value << lidar_renders;
  out << YAML::Key << "camera_renders" << YAML::Value << camera_renders;
  out << YAML::Key << "renders_skipped" << YAML::Value << renders_skipped;
  out << YAML::Key << "stale_poses" << YAML::Value << stale_poses;
  out << YAML::Key << "message" << YAML::Value << YAML::DoubleQuoted << message;
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("ScenarioSummary::ToYaml: YAML emitter failed: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

ScenarioSummary SummarizeScenario(const ScenarioSession& session, const RenderCounts& counts) {
  const VirtualWorld& world = session.world();
  const ScenarioStatus& status = world.status();
  const std::optional<scenario::EpisodeOutcome>& final_outcome = session.final_outcome();
  const scenario::EpisodeOutcome result = final_outcome ? *final_outcome : session.CurrentOutcome();
  ScenarioSummary summary;
  summary.scenario = world.scenario().name;
  summary.world = world.twin().name;
  summary.finished = final_outcome.has_value();
  summary.passed = summary.finished && result.passed;
  summary.scenario_time_s = status.time_s;
  summary.start_stamp_ns = status.start_t_ns;
  summary.end_stamp_ns = status.start_t_ns + SecondsToNs(status.time_s);
  summary.distance_m = result.distance_m;
  summary.route_progress_m = result.progress_m;
  summary.collisions = static_cast<std::uint32_t>(result.collisions);
  summary.road_exits = static_cast<std::uint32_t>(result.road_exits);
  summary.missed_turns = static_cast<std::uint32_t>(result.missed_turns);
  summary.junctions_passed = static_cast<std::uint32_t>(session.monitor().progress().junctions_passed());
  summary.min_time_to_collision_s = result.min_ttc_s;
  summary.message = summary.finished ? result.reason : kNotFinishedMessage;
  summary.lidar_renders = counts.lidar_renders;
  summary.camera_renders = counts.camera_renders;
  summary.renders_skipped = counts.renders_skipped;
  summary.stale_poses = counts.stale_poses;
  return summary;
}

}  // namespace svr::virtual_world
