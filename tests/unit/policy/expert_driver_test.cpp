// ExpertDriver unit behaviour on mocam_city: stopping behind a stopped obstacle, at a red light,
// yielding to a predicted cut-in, staying on the lane centre through turns; the throttle/brake
// inversion; configuration and factory errors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "svr/policy/expert_driver.h"
#include "svr/policy/policy.h"
#include "svr/vehicle/footprint.h"
#include "svr/world/world_loader.h"

namespace svr::policy {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

const world::World& Mocam() {
  static const world::World world = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  return world;
}

scenario::Route Avenue(double start_s = 1.4) { return scenario::Route(Mocam(), {{"main_ew", 0}}, {{"main_ew", 0}, start_s}); }

// Rear axle on main_ew lane 0 (y = -0.675) at lane s (x = s - 7), heading east.
vehicle::VehicleState OnAvenue(double s, double speed) {
  vehicle::VehicleState state;
  state.x = s - 7;
  state.y = -0.675;
  state.speed = speed;
  return state;
}

struct Trace {
  vehicle::VehicleState last;
  double max_abs_lateral_m = 0;
  double min_gap_m = 1e9;  // to the obstacle, footprint to footprint
  std::string last_reason;
};

// 100 Hz model, expert at 20 Hz, for `seconds`; `lights` and `obstacles` fixed unless
// `obstacle_at(t)` moves the obstacle.
Trace Simulate(ExpertDriver& expert, vehicle::VehicleState ego, double seconds, const std::vector<Obstacle>& obstacles,
               const std::map<std::string, world::LightState>& lights,
               const std::function<std::vector<Obstacle>(double)>& obstacles_at = nullptr) {
  const vehicle::VehicleParams params;
  const vehicle::BicycleModel model(params);
  Trace trace;
  DriveDecision decision;
  for (int step = 0; step * 0.01 < seconds; ++step) {
    const double t = step * 0.01;
    const std::vector<Obstacle> now = obstacles_at ? obstacles_at(t) : obstacles;
    if (step % 5 == 0) {
      PolicyInput input;
      input.time_s = t;
      input.ego_pose = {ego.x, ego.y, ego.yaw};
      input.ego_speed_mps = ego.speed;
      input.obstacles = now;
      input.lights = lights;
      decision = expert.Decide(input);
      trace.last_reason = decision.reason;
    }
    ego = model.Step(ego, decision.actuators, 0.01);
    trace.max_abs_lateral_m = std::max(trace.max_abs_lateral_m,
                                       std::abs(expert.route().ProjectNear({ego.x, ego.y}, expert.s(), 0.5, 1.0).lateral_m));
    for (const Obstacle& o : now) {
      vehicle::Footprint f;
      f.center = {o.pose.x, o.pose.y};
      f.yaw = o.pose.yaw;
      f.half_length = o.size.x() / 2;
      f.half_width = o.size.y() / 2;
      trace.min_gap_m = std::min(trace.min_gap_m, vehicle::Distance(f, vehicle::FootprintOf(ego, params)));
    }
  }
  trace.last = ego;
  return trace;
}

Obstacle CarAt(const std::string& id, double x, double y, double yaw = 0, Eigen::Vector2d velocity = {0, 0}) {
  Obstacle o;
  o.id = id;
  o.pose = {x, y, yaw};
  o.size = {0.32, 0.22};
  o.velocity_W = velocity;
  return o;
}

TEST(ExpertDriver, StopsBehindAStoppedObstacleAtTheStandstillGap) {
  ExpertDriver expert(Avenue(), vehicle::VehicleParams{});
  // A stopped car 2 m ahead of the ego's front bumper, in its lane (centre at x = -3.08 + 0.16).
  const Trace trace = Simulate(expert, OnAvenue(1.4, 0.5), 10.0, {CarAt("parked", -3.3, -0.675)}, {});
  EXPECT_NEAR(trace.last.speed, 0.0, 1e-9);
  // IDM's s0 = 0.2 m, bumper to bumper; the approach ends a little short of it, never inside.
  const double front = trace.last.x + 0.1 + 0.161;
  EXPECT_GT(-3.46 - front, 0.15);
  EXPECT_LT(-3.46 - front, 0.3);
  EXPECT_GT(trace.min_gap_m, 0.15);
  EXPECT_THAT(trace.last_reason, StartsWith("follow parked"));
}

TEST(ExpertDriver, IgnoresACarInTheNextLane) {
  ExpertDriver expert(Avenue(), vehicle::VehicleParams{});
  const Trace trace = Simulate(expert, OnAvenue(1.4, 0.5), 4.0, {CarAt("beside", -4.5, -0.225)}, {});
  EXPECT_NEAR(trace.last.speed, 0.5, 0.01);
}

TEST(ExpertDriver, StopsAtARedLightAndGoesOnGreen) {
  ExpertDriver expert(Avenue(), vehicle::VehicleParams{});
  const std::map<std::string, world::LightState> red{{"light_w_eb", world::LightState::kRed}};
  const Trace stopped = Simulate(expert, OnAvenue(1.4, 0.5), 12.0, {}, red);
  EXPECT_NEAR(stopped.last.speed, 0.0, 1e-9);
  // stop_w_eb at x = -3.5: the front bumper stands 5 cm before it, within 2 cm.
  const double front = stopped.last.x + 0.1 + 0.161;
  EXPECT_NEAR(-3.5 - front, 0.05, 0.02);
  EXPECT_EQ(stopped.last_reason, "red light light_w_eb");
  const Trace going =
      Simulate(expert, stopped.last, 3.0, {}, {{"light_w_eb", world::LightState::kGreen}});
  EXPECT_GT(going.last.x, stopped.last.x + 0.5);
}

TEST(ExpertDriver, GoesOnThroughYellowWhenItCannotStopComfortably) {
  // 10 cm before the line at 0.5 m/s: a comfortable stop needs 0.125 m.
  ExpertDriver expert(Avenue(3.5 - 0.261 - 0.05 - 0.1 + 7 - 7), vehicle::VehicleParams{});
  vehicle::VehicleState ego = OnAvenue(3.5 - 0.261 - 0.05 - 0.1, 0.5);
  const Trace trace = Simulate(expert, ego, 2.0, {}, {{"light_w_eb", world::LightState::kYellow}});
  EXPECT_GT(trace.last.x + 0.261, -3.5);
}

TEST(ExpertDriver, YieldsToACarPredictedToCutIn) {
  ExpertDriver expert(Avenue(), vehicle::VehicleParams{});
  // A car in lane 1, 0.3 m ahead of the ego's bumper, moving at 0.5 m/s diagonally into lane 0:
  // it is not in the corridor yet, but will be within the horizon.
  const Eigen::Vector2d v(0.45, -0.3);
  const auto at = [&](double t) {
    const double y = std::max(-0.675, -0.225 + v.y() * t);
    return std::vector<Obstacle>{CarAt("cutter", -4.9 + v.x() * t, y, std::atan2(v.y(), v.x()),
                                       y > -0.675 ? v : Eigen::Vector2d(0.45, 0))};
  };
  PolicyInput input;
  const vehicle::VehicleState ego = OnAvenue(1.4, 0.5);
  input.ego_pose = {ego.x, ego.y, ego.yaw};
  input.ego_speed_mps = 0.5;
  input.obstacles = at(0);
  const DriveDecision first = expert.Decide(input);
  EXPECT_THAT(first.reason, StartsWith("yield to cutter"));
  EXPECT_GT(first.actuators.brake, 0);
  ExpertDriver fresh(Avenue(), vehicle::VehicleParams{});
  const Trace trace = Simulate(fresh, ego, 6.0, {}, {}, at);
  EXPECT_GT(trace.min_gap_m, 0.1);
}

TEST(ExpertDriver, ReactionTimeBrakesHarderForAClosingLeadOnly) {
  PolicyInput input;
  const vehicle::VehicleState ego = OnAvenue(1.4, 0.5);
  input.ego_pose = {ego.x, ego.y, ego.yaw};
  input.ego_speed_mps = 0.5;
  const auto brake_with = [&](double reaction_time_s, const Obstacle& lead) {
    ExpertConfig config;
    config.reaction_time_s = reaction_time_s;
    ExpertDriver expert(Avenue(), vehicle::VehicleParams{}, config);
    input.obstacles = {lead};
    return expert.Decide(input).actuators;
  };
  // A stopped car 1 m ahead of the front bumper: closing at 0.5 m/s, 0.3 s eat 0.15 m of the gap.
  const Obstacle stopped = CarAt("stopped", -5.34 + 1.0 + 0.16, -0.675);
  EXPECT_GT(brake_with(0.3, stopped).brake, brake_with(0.0, stopped).brake + 0.01);
  // The same car driving away faster than the ego: nothing is closing, nothing changes.
  const Obstacle leaving = CarAt("leaving", -5.34 + 1.0 + 0.16, -0.675, 0, {0.8, 0});
  const vehicle::ActuatorCommand slow = brake_with(0.3, leaving);
  const vehicle::ActuatorCommand plain = brake_with(0.0, leaving);
  EXPECT_DOUBLE_EQ(slow.brake, plain.brake);
  EXPECT_DOUBLE_EQ(slow.throttle, plain.throttle);
}

TEST(ExpertDriver, YieldsToACarMovingOffAcrossItsPathBeforeItIsFast) {
  // Standing at a line, the ego's light green; a car 0.5 m to its right front starts to cross
  // northwards at 2 m/s^2. At 0.1 m/s constant velocity says it will not reach the lane within
  // the horizon; its acceleration says it will.
  const auto decide = [](double max_predicted_accel) {
    ExpertConfig config;
    config.max_predicted_accel_m_s2 = max_predicted_accel;
    ExpertDriver expert(Avenue(), vehicle::VehicleParams{}, config);
    PolicyInput input;
    const vehicle::VehicleState ego = OnAvenue(1.4, 0.0);
    input.ego_pose = {ego.x, ego.y, ego.yaw};
    input.obstacles = {CarAt("crosser", -4.9, -1.3, M_PI / 2, {0, 0})};
    expert.Decide(input);
    input.time_s = 0.05;
    input.obstacles = {CarAt("crosser", -4.9, -1.3, M_PI / 2, {0, 0.1})};
    return expert.Decide(input);
  };
  const DriveDecision constant_velocity = decide(0.0);
  const DriveDecision constant_acceleration = decide(2.0);
  EXPECT_GT(constant_velocity.actuators.throttle, 0.5) << constant_velocity.reason;
  EXPECT_THAT(constant_acceleration.reason, StartsWith("yield to crosser"));
  EXPECT_LT(constant_acceleration.actuators.throttle, constant_velocity.actuators.throttle);
}

// The smallest gap / speed while driving up from standstill to a stopped car @p gap_m ahead
// of the front bumper, over 6 s.
double MinTimeToCollisionDrivingUp(const ExpertConfig& config, double gap_m, double reaction_delay_s) {
  ExpertDriver expert(Avenue(), vehicle::VehicleParams{}, config);
  const vehicle::VehicleParams params;
  const vehicle::BicycleModel model(params);
  vehicle::VehicleState state = OnAvenue(1.4, 0.0);
  const double stopped_rear_x = state.x + 0.1 + 0.161 + gap_m;
  const Obstacle stopped = CarAt("stopped", stopped_rear_x + 0.16, -0.675);
  std::vector<PolicyInput> sensed;  // the expert decides from what it sensed reaction_delay_s ago
  double min_ttc_s = std::numeric_limits<double>::infinity();
  DriveDecision decision;
  for (int step = 0; step < 600; ++step) {
    if (step % 5 == 0) {
      PolicyInput input;
      input.time_s = step * 0.01;
      input.ego_pose = {state.x, state.y, state.yaw};
      input.ego_speed_mps = state.speed;
      input.obstacles = {stopped};
      sensed.push_back(input);
      const std::size_t late = static_cast<std::size_t>(std::llround(reaction_delay_s / 0.05));
      decision = expert.Decide(sensed[sensed.size() > late ? sensed.size() - 1 - late : 0]);
    }
    state = model.Step(state, decision.actuators, 0.01);
    const double gap = stopped_rear_x - (state.x + 0.1 + 0.161);
    if (state.speed > 1e-3) min_ttc_s = std::min(min_ttc_s, gap / state.speed);
  }
  return min_ttc_s;
}

TEST(ExpertDriver, ItsReactionTimeKeepsASecondToCollisionWhenItSensesLate) {
  for (const double gap_m : {0.4, 1.0, 2.0}) {
    ExpertConfig prompt;
    prompt.reaction_time_s = 0;
    const double with_reaction = MinTimeToCollisionDrivingUp(ExpertConfig{}, gap_m, 0.3);
    EXPECT_GE(with_reaction, 1.1) << "gap " << gap_m;
    EXPECT_LT(MinTimeToCollisionDrivingUp(prompt, gap_m, 0.3), with_reaction - 0.05) << "gap " << gap_m;
  }
}

TEST(ExpertDriver, KeepsTheLaneCentreThroughTheTurnsAndTheRing) {
  const scenario::Route route(Mocam(), {{"main_ew", 1}, {"west_ns", 1}, {"ring", 0}}, {{"main_ew", 1}, 1.4});
  ExpertDriver expert(route, vehicle::VehicleParams{});
  vehicle::VehicleState ego;
  ego.x = -5.6;
  ego.y = -0.225;
  ego.speed = 0.5;
  const Trace trace = Simulate(expert, ego, 40.0, {}, {});
  // Within 6 cm of the path: the LIMO's 0.115 m clearance to a 0.45 m lane's edges keeps half.
  EXPECT_LT(trace.max_abs_lateral_m, 0.06);
  EXPECT_GT(expert.s(), route.start_s() + 18.0);
}

TEST(LongitudinalCommand, InvertsTheVehicleModel) {
  const vehicle::VehicleParams params;
  const vehicle::BicycleModel model(params);
  for (const double accel : {0.5, 0.1, -0.1, -0.25, -1.5}) {
    vehicle::VehicleState state;
    state.speed = 0.5;
    const vehicle::ActuatorCommand command = LongitudinalCommand(params, 0.5, accel, 0.5);
    EXPECT_TRUE(command.throttle == 0 || command.brake == 0);
    const vehicle::VehicleState next = model.Step(state, command, 0.01);
    EXPECT_NEAR(next.accel, accel, 0.01) << accel;
  }
  // At standstill: hold, or enough throttle to beat rolling resistance.
  EXPECT_DOUBLE_EQ(LongitudinalCommand(params, 0, -1, 0.5).brake, 0.5);
  EXPECT_DOUBLE_EQ(LongitudinalCommand(params, 0, 0.3, 0.5).throttle, 0.5);
}

TEST(ExpertConfig, ValidateNamesTheFieldAndValue) {
  ExpertConfig config;
  config.max_accel_m_s2 = 0.9;
  try {
    config.Validate(vehicle::VehicleParams{});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("ExpertConfig.max_accel_m_s2 must be in (0, max_accel_m_s2 - "
                                    "rolling_resistance_m_s2 = 0.8] of the vehicle, got 0.9"));
  }
  config = {};
  config.target_speed_mps = 2;
  EXPECT_THROW(config.Validate(vehicle::VehicleParams{}), std::invalid_argument);
  config = {};
  config.reaction_time_s = -0.1;
  EXPECT_THROW(config.Validate(vehicle::VehicleParams{}), std::invalid_argument);
  config.reaction_time_s = std::nan("");
  EXPECT_THROW(config.Validate(vehicle::VehicleParams{}), std::invalid_argument);
}

TEST(MakePolicy, BuildsKnownPoliciesAndRejectsUnknownNames) {
  const scenario::Route route = Avenue();
  PolicyContext context;
  context.route = &route;
  EXPECT_EQ(MakePolicy("expert", context)->name(), "expert");
  EXPECT_TRUE(MakePolicy("expert", context)->privileged());
  EXPECT_EQ(MakePolicy("cruise", context)->name(), "cruise");
  try {
    MakePolicy("cil", context);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown policy 'cil'; known policies: cruise, expert"));
  }
  context.route = nullptr;
  try {
    MakePolicy("expert", context);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("policy 'expert' needs a route"));
  }
}

}  // namespace
}  // namespace svr::policy
