#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "svr/virtual_world/scenario_summary.h"
#include "virtual_world_test_support.h"

namespace svr::virtual_world {
namespace {

using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using namespace svr::virtual_world::testing;

/// The keys scripts and tests read, in the order the file has them.
const std::vector<std::string> kSummaryKeys = {
    "scenario",       "world",         "finished",     "passed",           "scenario_time_s",
    "distance_m",     "route_progress_m", "collisions", "road_exits",      "missed_turns",
    "junctions_passed", "min_time_to_collision_s", "lidar_renders", "camera_renders", "renders_skipped",
    "stale_poses",    "message"};

ScenarioSummary AFailedRun() {
  ScenarioSummary summary;
  summary.scenario = "cut_in";
  summary.world = "mocam_city";
  summary.finished = true;
  summary.passed = false;
  summary.scenario_time_s = 20.0;
  summary.start_stamp_ns = kT0Ns;
  summary.end_stamp_ns = kT0Ns + 20 * 1'000 * kMs;
  summary.distance_m = 9.876543;
  summary.route_progress_m = 9.5;
  summary.collisions = 1;
  summary.road_exits = 0;
  summary.missed_turns = 2;
  summary.junctions_passed = 3;
  summary.min_time_to_collision_s = 12.3456789;
  summary.message = "collision with cutter at 10.7 s";
  summary.lidar_renders = 200;
  summary.camera_renders = 100;
  summary.renders_skipped = 4;
  summary.stale_poses = 5;
  return summary;
}

std::vector<std::string> KeysOf(const YAML::Node& map) {
  std::vector<std::string> keys;
  for (const auto& entry : map) keys.push_back(entry.first.as<std::string>());
  return keys;
}

std::vector<std::string> LinesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ScenarioSummaryYaml, ParsesBackToEveryFieldButTheStamps) {
  const ScenarioSummary summary = AFailedRun();
  const YAML::Node yaml = YAML::Load(summary.ToYaml());
  ASSERT_TRUE(yaml.IsMap());
  EXPECT_THAT(KeysOf(yaml), ElementsAreArray(kSummaryKeys));
  EXPECT_EQ(yaml["scenario"].as<std::string>(), "cut_in");
  EXPECT_EQ(yaml["world"].as<std::string>(), "mocam_city");
  EXPECT_TRUE(yaml["finished"].as<bool>());
  EXPECT_FALSE(yaml["passed"].as<bool>());
  EXPECT_DOUBLE_EQ(yaml["scenario_time_s"].as<double>(), 20.0);
  // Six significant digits: 9.876543 -> 9.87654.
  EXPECT_DOUBLE_EQ(yaml["distance_m"].as<double>(), 9.87654);
  EXPECT_DOUBLE_EQ(yaml["route_progress_m"].as<double>(), 9.5);
  EXPECT_EQ(yaml["collisions"].as<int>(), 1);
  EXPECT_EQ(yaml["road_exits"].as<int>(), 0);
  EXPECT_EQ(yaml["missed_turns"].as<int>(), 2);
  EXPECT_EQ(yaml["junctions_passed"].as<int>(), 3);
  // To the microsecond, however many digits before the point: 12.3456789 -> 12.345679.
  EXPECT_DOUBLE_EQ(yaml["min_time_to_collision_s"].as<double>(), 12.345679);
  EXPECT_EQ(yaml["lidar_renders"].as<int>(), 200);
  EXPECT_EQ(yaml["camera_renders"].as<int>(), 100);
  EXPECT_EQ(yaml["renders_skipped"].as<int>(), 4);
  EXPECT_EQ(yaml["stale_poses"].as<int>(), 5);
  EXPECT_EQ(yaml["message"].as<std::string>(), "collision with cutter at 10.7 s");
}

TEST(ScenarioSummaryYaml, OneKeyValueLineEachAsTheScriptsReadIt) {
  // deploy/run_main.sh takes field 2 of the line whose field 1 is "key:"; the integration
  // tests look for "passed: true", "road_exits: 0" and "collisions: 0".
  ScenarioSummary summary = AFailedRun();
  summary.passed = true;
  summary.collisions = 0;
  const std::vector<std::string> lines = LinesOf(summary.ToYaml());
  ASSERT_EQ(lines.size(), kSummaryKeys.size());
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i].rfind(kSummaryKeys[i] + ": ", 0), 0U) << lines[i];
  EXPECT_THAT(lines, ::testing::Contains("passed: true"));
  EXPECT_THAT(lines, ::testing::Contains("road_exits: 0"));
  EXPECT_THAT(lines, ::testing::Contains("collisions: 0"));
  EXPECT_THAT(lines, ::testing::Contains("distance_m: 9.87654"));
  EXPECT_THAT(lines, ::testing::Contains("min_time_to_collision_s: 12.345679"));
  EXPECT_THAT(lines, ::testing::Contains("message: \"collision with cutter at 10.7 s\""));
  EXPECT_EQ(summary.ToYaml().back(), '\n');
}

TEST(ScenarioSummaryYaml, NoTimeToCollisionIsInfinity) {
  ScenarioSummary summary = AFailedRun();
  summary.min_time_to_collision_s = std::numeric_limits<double>::infinity();
  const std::string text = summary.ToYaml();
  EXPECT_THAT(text, HasSubstr("min_time_to_collision_s: .inf\n"));
  const double parsed = YAML::Load(text)["min_time_to_collision_s"].as<double>();
  EXPECT_TRUE(std::isinf(parsed) && parsed > 0) << parsed;
}

TEST(ScenarioSummaryYaml, AMessageWithQuotesAndColonsSurvives) {
  ScenarioSummary summary = AFailedRun();
  summary.message = "left the road: at \"x_west\"; missed turn \\ twice";
  EXPECT_EQ(YAML::Load(summary.ToYaml())["message"].as<std::string>(), summary.message);
  summary.message = "";
  EXPECT_THAT(summary.ToYaml(), HasSubstr("message: \"\"\n"));
}

TEST(ScenarioSummaryTable, SaysTheOutcomeWhyAndTheCounts) {
  const std::string table = AFailedRun().ToTable();
  EXPECT_THAT(table, HasSubstr("| scenario | cut_in (mocam_city) |\n|---|---|\n"));
  EXPECT_THAT(table, HasSubstr("| outcome | FAILED |"));
  EXPECT_THAT(table, HasSubstr("| why | collision with cutter at 10.7 s |"));
  EXPECT_THAT(table, HasSubstr("| distance driven | 9.88 m |"));
  EXPECT_THAT(table, HasSubstr("| missed turns | 2 (junctions passed: 3) |"));
  EXPECT_THAT(table, HasSubstr("| min time-to-collision | 12.35 s |"));
  EXPECT_THAT(table, HasSubstr("| virtual lidar / camera renders | 200 / 100 |"));
  ScenarioSummary unfinished = AFailedRun();
  unfinished.finished = false;
  EXPECT_THAT(unfinished.ToTable(), HasSubstr("| outcome | NOT FINISHED |"));
}

TEST(FormatSeconds, TwoDecimalsOrNone) {
  EXPECT_EQ(FormatSeconds(1.234), "1.23 s");
  EXPECT_EQ(FormatSeconds(std::numeric_limits<double>::infinity()), "none");
}

TEST(DescribeRun, CollisionAndFinishLinesSayWhatHappened) {
  CollisionEvent contact;
  contact.other = "cutter";
  contact.time_s = 10.704;
  contact.min_ttc_before_s = 0.4249;
  EXPECT_EQ(DescribeCollision(contact),
            "collision of the ego with cutter at t = 10.70 s (min time-to-collision before it 0.42 s)");
  scenario::EpisodeOutcome outcome;
  outcome.passed = true;
  EXPECT_EQ(DescribeFinish("cut_in", outcome), "scenario cut_in finished: passed");
  outcome.passed = false;
  outcome.reason = "collision with cutter at 10.7 s";
  EXPECT_EQ(DescribeFinish("cut_in", outcome), "scenario cut_in finished: FAILED (collision with cutter at 10.7 s)");
}

TEST(DescribeRun, ProgressLineHasTimeDistanceAndCounts) {
  ScenarioSession session(CutInConfig(), 1.0, 2.0);
  for (int k = 0; k < 100; ++k) {
    const std::int64_t t_ns = kT0Ns + k * kTickNs;
    session.Tick(t_ns, PoseOf(BlindEgo(session.world(), k * 0.02), t_ns));
  }
  const std::string line = DescribeProgress(session);
  EXPECT_THAT(line, HasSubstr("scenario " + session.world().scenario().name + ": t = "));
  std::ostringstream time;
  time << std::fixed << std::setprecision(1) << std::setw(5) << session.world().status().time_s << " / ";
  EXPECT_THAT(line, HasSubstr(time.str()));
  EXPECT_THAT(line, HasSubstr(", collisions 0, road exits 0, min TTC "));
}

TEST(SummarizeScenario, BeforeTheEndSaysSoWithTheVerdictSoFar) {
  ScenarioSession session(CutInConfig(), 1.0, 2.0);
  for (int k = 0; k < 100; ++k) {  // 0 .. 1.98 s
    const std::int64_t t_ns = kT0Ns + k * kTickNs;
    session.Tick(t_ns, PoseOf(BlindEgo(session.world(), k * 0.02), t_ns));
  }
  const ScenarioSummary summary = SummarizeScenario(session, {7, 3, 2, 1});
  EXPECT_EQ(summary.scenario, "cut_in");
  EXPECT_EQ(summary.world, session.world().twin().name);
  EXPECT_FALSE(summary.finished);
  EXPECT_FALSE(summary.passed);
  EXPECT_EQ(summary.message, "the scenario did not reach its end");
  EXPECT_NEAR(summary.scenario_time_s, 1.98, 1e-9);
  EXPECT_EQ(summary.start_stamp_ns, kT0Ns);
  EXPECT_EQ(summary.end_stamp_ns, kT0Ns + 99 * kTickNs);
  // 0.5 m/s for 1.98 s.
  EXPECT_NEAR(summary.distance_m, 0.99, 0.01);
  EXPECT_EQ(summary.collisions, 0U);
  EXPECT_EQ(summary.lidar_renders, 7U);
  EXPECT_EQ(summary.camera_renders, 3U);
  EXPECT_EQ(summary.renders_skipped, 2U);
  EXPECT_EQ(summary.stale_poses, 1U);
}

TEST(SummarizeScenario, AtTheEndGivesTheFinalOutcome) {
  ScenarioSession session(CutInConfig(), 1.0, 2.0);
  for (int k = 0; k < 1100 && !session.final_outcome(); ++k) {
    const std::int64_t t_ns = kT0Ns + k * kTickNs;
    session.Tick(t_ns, PoseOf(BlindEgo(session.world(), k * 0.02), t_ns));
  }
  ASSERT_TRUE(session.final_outcome().has_value());
  const ScenarioSummary summary = SummarizeScenario(session, {});
  EXPECT_TRUE(summary.finished);
  EXPECT_FALSE(summary.passed);
  EXPECT_EQ(summary.message, session.final_outcome()->reason);
  EXPECT_THAT(summary.message, HasSubstr("collision with cutter"));
  EXPECT_GE(summary.collisions, 1U);
  EXPECT_EQ(summary.end_stamp_ns, *session.last_tick_ns());
  EXPECT_LT(summary.min_time_to_collision_s, 3.0);
  EXPECT_EQ(summary.junctions_passed, static_cast<std::uint32_t>(session.monitor().progress().junctions_passed()));
}

}  // namespace
}  // namespace svr::virtual_world
