#include "svr/eval/stop_and_go.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace svr::eval {
namespace {

// Always wants to drive on: throttle 0.6, a little steer.
class GoingDriver : public policy::Policy {
 public:
  policy::DriveDecision Decide(const policy::PolicyInput&) override {
    policy::DriveDecision decision;
    decision.actuators.steer = 0.1;
    decision.actuators.throttle = 0.6;
    decision.reason = "cruise";
    return decision;
  }
  std::string name() const override { return "going"; }
  bool privileged() const override { return true; }
};

constexpr double kPeriodS = 0.05;

/// What a drive of @p seconds showed: a point-mass vehicle (throttle accelerates at 1 m/s^2 up
/// to 0.5 m/s, brake decelerates at 2 m/s^2) driven by the policy.
struct Drive {
  std::uint64_t events = 0;
  std::vector<double> stand_s;  ///< each standing stretch at 0 m/s while stopping
  double stopping_s = 0;
  double driving_s = 0;
};

Drive RunDrive(const StopAndGoConfig& config, double seconds) {
  StopAndGoPolicy policy(std::make_unique<GoingDriver>(), config);
  Drive drive;
  double speed = 0;
  double standing = 0;
  for (int k = 0; k * kPeriodS < seconds; ++k) {
    policy::PolicyInput input;
    input.time_s = k * kPeriodS;
    input.ego_speed_mps = speed;
    const policy::DriveDecision applied = policy.Decide(input);
    EXPECT_DOUBLE_EQ(policy.label().actuators.throttle, 0.6);  // the label is the driver's own
    EXPECT_DOUBLE_EQ(applied.actuators.steer, 0.1);            // steer always passes
    if (policy.stopping()) {
      EXPECT_DOUBLE_EQ(applied.actuators.throttle, 0);
      EXPECT_DOUBLE_EQ(applied.actuators.brake, config.brake);
      drive.stopping_s += kPeriodS;
      if (speed == 0) standing += kPeriodS;
    } else {
      EXPECT_DOUBLE_EQ(applied.actuators.throttle, 0.6);
      drive.driving_s += kPeriodS;
      if (standing > 0) drive.stand_s.push_back(standing);
      standing = 0;
    }
    speed = std::clamp(speed + kPeriodS * (applied.actuators.throttle - 2 * applied.actuators.brake), 0.0, 0.5);
  }
  drive.events = policy.events();
  return drive;
}

TEST(StopAndGoPolicy, StopsAsOftenAsConfiguredStandsForTheDrawnTimeAndHandsBack) {
  StopAndGoConfig config;
  config.events_per_s = 0.1;
  config.min_stand_s = 1.0;
  config.max_stand_s = 2.0;
  const Drive drive = RunDrive(config, 2000.0);
  // Events come per second of moving time: about 0.1 x the driving time (Poisson, +- 4 sigma).
  const double expected = config.events_per_s * drive.driving_s;
  EXPECT_NEAR(static_cast<double>(drive.events), expected, 4 * std::sqrt(expected));
  ASSERT_GE(drive.stand_s.size(), drive.events - 1);  // the last may still be running
  for (const double stand : drive.stand_s) {
    EXPECT_GE(stand, config.min_stand_s - 2 * kPeriodS);
    EXPECT_LE(stand, config.max_stand_s + 2 * kPeriodS);
  }
}

TEST(StopAndGoPolicy, NoEventsAtZeroRateOrWithoutFiniteTimeAndNoneWhileStanding) {
  StopAndGoConfig none;
  none.events_per_s = 0;
  EXPECT_EQ(RunDrive(none, 200.0).events, 0U);

  StopAndGoConfig config;
  config.events_per_s = 10;
  StopAndGoPolicy policy(std::make_unique<GoingDriver>(), config);
  for (int k = 0; k < 200; ++k) {  // standing still (speed below min_speed_mps): never starts one
    policy::PolicyInput input;
    input.time_s = k * kPeriodS;
    input.ego_speed_mps = 0.1;
    EXPECT_DOUBLE_EQ(policy.Decide(input).actuators.throttle, 0.6);
  }
  EXPECT_EQ(policy.events(), 0U);
  policy::PolicyInput bad;
  bad.time_s = std::numeric_limits<double>::quiet_NaN();
  bad.ego_speed_mps = 0.4;
  EXPECT_DOUBLE_EQ(policy.Decide(bad).actuators.throttle, 0.6);  // passes the driver through
}

TEST(StopAndGoPolicy, SameSeedSameStopsAndInvalidConfigsAreNamed) {
  StopAndGoConfig config;
  config.events_per_s = 0.2;
  config.seed = 7;
  EXPECT_EQ(RunDrive(config, 300.0).stand_s, RunDrive(config, 300.0).stand_s);
  config.seed = 8;
  const Drive other = RunDrive(config, 300.0);
  config.seed = 7;
  EXPECT_NE(RunDrive(config, 300.0).stand_s, other.stand_s);

  StopAndGoConfig bad;
  bad.brake = 0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = {};
  bad.max_stand_s = 0.1;  // below min_stand_s
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = {};
  bad.events_per_s = std::numeric_limits<double>::infinity();
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  EXPECT_THROW(StopAndGoPolicy(nullptr, StopAndGoConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace svr::eval
