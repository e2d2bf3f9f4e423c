#include "svr/eval/delayed_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace svr::eval {
namespace {

// Decides "seen <time of its input>" and remembers every input time it was given.
class RecordingPolicy : public policy::Policy {
 public:
  explicit RecordingPolicy(std::vector<double>* seen) : seen_(seen) {}
  policy::DriveDecision Decide(const policy::PolicyInput& input) override {
    seen_->push_back(input.time_s);
    policy::DriveDecision decision;
    decision.reason = "seen " + std::to_string(input.time_s);
    decision.actuators.throttle = input.time_s;
    return decision;
  }
  std::string name() const override { return "recording"; }
  bool privileged() const override { return true; }

 private:
  std::vector<double>* seen_;
};

policy::PolicyInput InputAt(double t_s) {
  policy::PolicyInput input;
  input.time_s = t_s;
  return input;
}

constexpr double kPeriodS = 0.05;

TEST(DelayedPolicy, DecidesFromTheNewestInputThatIsOldEnough) {
  std::vector<double> seen;
  DelayedPolicy delayed(std::make_unique<RecordingPolicy>(&seen), {0.1, 1});
  for (int k = 0; k < 6; ++k) delayed.Decide(InputAt(k * kPeriodS));
  // 0 and 0.05 s: nothing is 0.1 s old yet, the first input stands in; then always 0.1 s late.
  const std::vector<double> expected = {0.0, 0.0, 0.0, 0.05, 0.10, 0.15};
  ASSERT_EQ(seen.size(), expected.size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_NEAR(seen[i], expected[i], 1e-12) << i;
}

TEST(DelayedPolicy, HoldsItsDecisionBetweenDecidingCalls) {
  std::vector<double> seen;
  DelayedPolicy delayed(std::make_unique<RecordingPolicy>(&seen), {0.0, 3});
  std::vector<double> throttles;
  for (int k = 0; k < 7; ++k) throttles.push_back(delayed.Decide(InputAt(k * kPeriodS)).actuators.throttle);
  EXPECT_EQ(seen.size(), 3U);  // calls 0, 3 and 6
  const std::vector<double> expected = {0, 0, 0, 0.15, 0.15, 0.15, 0.30};
  for (std::size_t i = 0; i < throttles.size(); ++i) EXPECT_NEAR(throttles[i], expected[i], 1e-12) << i;
  EXPECT_EQ(delayed.name(), "recording");
  EXPECT_TRUE(delayed.privileged());
}

TEST(DelayedPolicy, AnInputWithoutAStampIsDecidedOnAndKeepsNothingOld) {
  std::vector<double> seen;
  DelayedPolicy delayed(std::make_unique<RecordingPolicy>(&seen), {0.1, 1});
  for (int k = 0; k < 4; ++k) delayed.Decide(InputAt(k * kPeriodS));
  delayed.Decide(InputAt(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_TRUE(std::isnan(seen.back()));
  delayed.Decide(InputAt(0.25));  // the NaN input is dropped as soon as a stamped one is old enough
  delayed.Decide(InputAt(0.40));
  EXPECT_NEAR(seen.back(), 0.25, 1e-12);
}

TEST(DelayedPolicy, RefusesABadDelayOrNoPolicy) {
  std::vector<double> seen;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const PolicyDelay& bad : {PolicyDelay{-0.1, 1}, PolicyDelay{nan, 1}, PolicyDelay{11.0, 1}, PolicyDelay{0, 0},
                                 PolicyDelay{0, 101}}) {
    EXPECT_THROW(DelayedPolicy(std::make_unique<RecordingPolicy>(&seen), bad), std::invalid_argument);
  }
  EXPECT_THROW(DelayedPolicy(nullptr, PolicyDelay{}), std::invalid_argument);
}

}  // namespace
}  // namespace svr::eval
