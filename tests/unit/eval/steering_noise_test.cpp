#include "svr/eval/steering_noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace svr::eval {
namespace {

// Steers a fixed amount, whatever it sees.
class SteadyDriver : public policy::Policy {
 public:
  explicit SteadyDriver(double steer) : steer_(steer) {}
  policy::DriveDecision Decide(const policy::PolicyInput&) override {
    policy::DriveDecision decision;
    decision.actuators.steer = steer_;
    decision.actuators.throttle = 0.3;
    decision.reason = "steady";
    return decision;
  }
  std::string name() const override { return "steady"; }
  bool privileged() const override { return false; }

 private:
  double steer_;
};

constexpr double kPeriodS = 0.05;

std::vector<double> Perturbations(const SteeringNoiseConfig& config, double seconds, double steer = 0.1) {
  NoisySteeringPolicy noisy(std::make_unique<SteadyDriver>(steer), config);
  std::vector<double> out;
  for (int k = 0; k * kPeriodS < seconds; ++k) {
    policy::PolicyInput input;
    input.time_s = k * kPeriodS;
    const policy::DriveDecision applied = noisy.Decide(input);
    EXPECT_DOUBLE_EQ(noisy.label().actuators.steer, steer);  // the label is the driver's own
    EXPECT_EQ(noisy.label().reason, "steady");
    EXPECT_DOUBLE_EQ(applied.actuators.throttle, 0.3);
    EXPECT_NEAR(applied.actuators.steer, std::clamp(steer + noisy.perturbation(), -1.0, 1.0), 1e-12);  // held = steer
    out.push_back(noisy.perturbation());
  }
  return out;
}

TEST(NoisySteeringPolicy, PulsesAreTriangularBoundedAndAsFrequentAsConfigured) {
  SteeringNoiseConfig config;
  config.events_per_s = 0.5;
  config.max_amplitude = 0.4;
  const std::vector<double> p = Perturbations(config, 400.0);
  int pulses = 0;
  double largest = 0;
  for (std::size_t k = 1; k < p.size(); ++k) {
    if (p[k - 1] == 0 && p[k] != 0) ++pulses;
    largest = std::max(largest, std::abs(p[k]));
    EXPECT_LE(std::abs(p[k]), config.max_amplitude + 1e-12);
    // Continuous: a ramp of at most 2 x peak / min duration per second.
    EXPECT_LE(std::abs(p[k] - p[k - 1]), 2 * config.max_amplitude / config.min_duration_s * kPeriodS + 1e-9) << k;
  }
  // Pulses follow each other at 1 / rate + the mean duration: 400 s / (2 + 1.25 s) = 123.
  EXPECT_GT(pulses, 90);
  EXPECT_LT(pulses, 160);
  EXPECT_GT(largest, 0.35);
  EXPECT_GT(*std::max_element(p.begin(), p.end()), 0);  // both ways
  EXPECT_LT(*std::min_element(p.begin(), p.end()), 0);
}

TEST(NoisySteeringPolicy, SameSeedSameNoiseOtherSeedOtherNoise) {
  SteeringNoiseConfig config;
  const std::vector<double> a = Perturbations(config, 60.0);
  EXPECT_EQ(a, Perturbations(config, 60.0));
  config.seed = 2;
  EXPECT_NE(a, Perturbations(config, 60.0));
}

TEST(NoisySteeringPolicy, NoEventsIsTheDriverItselfAndTheSteerStaysInRange) {
  SteeringNoiseConfig none;
  none.events_per_s = 0;
  for (double v : Perturbations(none, 30.0)) EXPECT_EQ(v, 0);
  SteeringNoiseConfig strong;
  strong.events_per_s = 2;
  strong.max_amplitude = 1.0;
  Perturbations(strong, 30.0, 0.9);  // checks the clamp at every call
}

TEST(NoisySteeringPolicy, ANonFiniteOrFarFutureTimeNeitherHangsNorCorruptsTheSteer) {
  SteeringNoiseConfig config;
  config.events_per_s = 10;
  NoisySteeringPolicy noisy(std::make_unique<SteadyDriver>(0.1), config);
  policy::PolicyInput input;
  for (const double t : {0.0, std::numeric_limits<double>::quiet_NaN(), 1e15, std::numeric_limits<double>::infinity(),
                         1e15 + 1.0}) {
    input.time_s = t;
    const double steer = noisy.Decide(input).actuators.steer;
    EXPECT_TRUE(std::isfinite(steer)) << "t = " << t;
    EXPECT_LE(std::abs(steer - 0.1), config.max_amplitude + 1e-12) << "t = " << t;
  }
}

TEST(SteeringNoiseConfig, RefusesBadValuesNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto refuses = [](SteeringNoiseConfig config, const char* field) {
    try {
      config.Validate();
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SteeringNoiseConfig c;
  c.events_per_s = nan;
  refuses(c, "events_per_s");
  c = {};
  c.min_duration_s = 0;
  refuses(c, "min_duration_s");
  c = {};
  c.max_duration_s = 0.1;
  refuses(c, "max_duration_s");
  c = {};
  c.max_amplitude = 1.5;
  refuses(c, "max_amplitude");
  EXPECT_THROW(NoisySteeringPolicy(nullptr, SteeringNoiseConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace svr::eval
