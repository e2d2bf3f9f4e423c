// The colocation evaluation on the simulated robot (svr/eval/colocation_evaluation.h): the
// expert drives the start of a scenario in each world with the robot's real 20 Hz lidar; LIS must find the
// 0.3 m / 2 deg calibration error and keep the twin on the robot, plain LIO must not (it
// has no way to), and publishing at 5 Hz must cost VR consistency.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "svr/eval/colocation_evaluation.h"

namespace svr::eval {
namespace {

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

// RMS of the virtual position and heading errors after the first `settle_s` of driving.
std::pair<double, double> SettledRms(const MethodResult& r, double settle_s) {
  double p = 0, h = 0;
  int n = 0;
  for (const TimedError& e : r.virtual_errors) {
    if (e.t_s < settle_s) continue;
    p += e.position_m * e.position_m;
    h += e.heading_rad * e.heading_rad;
    ++n;
  }
  return {std::sqrt(p / n), std::sqrt(h / n)};
}

class ColocationOnTheSimulatedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ColocationOnTheSimulatedRobot, LisFindsTheCalibrationErrorAndKeepsTheTwinOnTheRobot) {
  SequenceSpec spec;
  spec.name = GetParam();
  spec.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + GetParam() + ".yaml";
  spec.duration_s = 5;
  spec.lidar_rate_hz = 20;
  spec.lidar_columns = 1800;
  const std::vector<Method> all = StandardMethods(RobotColocationConfig());
  const std::vector<Method> methods = {all[0], all[1], all[2]};  // LIS, LIS at 5 Hz, plain LIO
  const std::vector<MethodResult> results = RunSequence(spec, methods);
  ASSERT_EQ(results.size(), 3u);
  const MethodResult& lis = results[0];
  const MethodResult& lis5 = results[1];
  const MethodResult& lio = results[2];
  ASSERT_EQ(lis.final_status, "tracking");
  ASSERT_GT(lis.vr_error_m.size(), 20u);
  ASSERT_GT(lis.scans_processed, 80u);  // 20 Hz over 5 s (after the rest)

  // The twin's lidar from LIS's poses matches the real scan to about a centimetre.
  EXPECT_LT(Mean(lis.vr_error_m), 0.015);
  const auto [lis_position, lis_heading] = SettledRms(lis, 2.0);
  // The worlds differ by per-object errors of a few cm, so the best alignment of surfaces
  // is a few cm from the nominal offset: 4 cm / 0.5 deg, against a 30 cm / 2 deg start.
  EXPECT_LT(lis_position, 0.04);
  EXPECT_LT(lis_heading, 0.5 * M_PI / 180);
  // Plain LIO keeps the calibration error.
  const auto [lio_position, lio_heading] = SettledRms(lio, 2.0);
  EXPECT_GT(lio_position, 0.15);
  EXPECT_GT(Mean(lio.vr_error_m), 2 * Mean(lis.vr_error_m));
  // Poses at 5 Hz (held between updates) lag the moving robot.
  EXPECT_GT(Mean(lis5.vr_error_m), Mean(lis.vr_error_m));
  EXPECT_GT(SettledRms(lis5, 2.0).first, lis_position);
  std::printf("%s: VR LIS %.2f / 5 Hz %.2f / LIO %.2f cm; settled position LIS %.2f LIO %.2f cm, heading LIS %.3f deg\n",
              GetParam().c_str(), 100 * Mean(lis.vr_error_m), 100 * Mean(lis5.vr_error_m), 100 * Mean(lio.vr_error_m),
              100 * lis_position, 100 * lio_position, lis_heading * 180 / M_PI);
}

// The closed loop's collision test runs on the twin at the pose colocation published: a
// collision the ground truth sees must be seen with LIS too, at nearly the same time. The
// blind driver makes the scenario's cutter hit the robot.
TEST_P(ColocationOnTheSimulatedRobot, TheColocatedTwinMeetsTheAgentsWhenTheRobotDoes) {
  SequenceSpec spec;
  spec.name = GetParam();
  spec.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + GetParam() + ".yaml";
  spec.driver = "cruise";
  spec.duration_s = 13;  // the cutter hits at 10-12 s
  spec.lidar_rate_hz = 20;
  spec.lidar_columns = 1800;
  const std::vector<Method> all = StandardMethods(RobotColocationConfig());
  const std::vector<Method> methods = {all[0], all[2], all.back()};  // LIS, plain LIO, ground truth 100 Hz
  ASSERT_EQ(all.back().name.rfind("reference", 0), 0u);
  const std::vector<MethodResult> results = RunSequence(spec, methods);
  const MethodResult& truth = results[2];
  ASSERT_FALSE(truth.contacts.empty()) << "the blind driver should have hit an agent";
  const ContactComparison lis = CompareContacts(truth.contacts, results[0].contacts, 0.1);
  const ContactComparison lio = CompareContacts(truth.contacts, results[1].contacts, 0.1);
  for (const ContactEvent& c : truth.contacts) std::printf("%s: truth contact with %s at %.2f s\n", GetParam().c_str(), c.agent.c_str(), c.t_s);
  for (const ContactEvent& c : results[0].contacts) std::printf("%s: LIS contact with %s at %.2f s\n", GetParam().c_str(), c.agent.c_str(), c.t_s);
  for (const ContactEvent& c : results[1].contacts) std::printf("%s: LIO contact with %s at %.2f s\n", GetParam().c_str(), c.agent.c_str(), c.t_s);
  EXPECT_EQ(lis.missed, 0);
  EXPECT_EQ(lis.spurious, 0);
  EXPECT_EQ(lis.matched, lis.truth);
  // The comparison tells a twin that is off: plain LIO keeps the calibration error (~0.3 m).
  EXPECT_GT(lio.missed + lio.spurious, 0);
  std::printf("%s: LIS matched %d / %d contacts (max time error %.3f s); LIO matched %d, missed %d, spurious %d\n",
              GetParam().c_str(), lis.matched, lis.truth, lis.max_time_error_s, lio.matched, lio.missed, lio.spurious);
}

TEST(CompareContacts, MatchesByAgentWithinTheTolerance) {
  const std::vector<ContactEvent> truth = {{"cutter", 5.0}, {"walker", 8.0}};
  const ContactComparison c = CompareContacts(truth, {{"walker", 8.05}, {"cutter", 5.5}, {"parked", 3.0}}, 0.1);
  EXPECT_EQ(c.truth, 2);
  EXPECT_EQ(c.matched, 1);
  EXPECT_EQ(c.missed, 1);    // the cutter 0.5 s late is not the same contact
  EXPECT_EQ(c.spurious, 2);  // ... nor is the late cutter, and the parked car was never hit
  EXPECT_NEAR(c.max_time_error_s, 0.05, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BothWorlds, ColocationOnTheSimulatedRobot, ::testing::Values("cut_in", "agx_cut_in"));

}  // namespace
}  // namespace svr::eval
