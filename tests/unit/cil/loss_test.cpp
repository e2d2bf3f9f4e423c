// ComputeLoss (svr/cil/loss.h): the weighted L2 of the paper's footnote on the selected branch
// plus the speed term, worked out by hand; L1; zero weights ignoring their error; the other
// branches not counting.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include <torch/torch.h>

#include "cil_test_util.h"
#include "svr/cil/loss.h"

namespace svr::cil {
namespace {

using test::OneThreadTest;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using LossTest = OneThreadTest;

/// Float arithmetic on values of order 1.
constexpr double kTolerance = 1e-6;

/// Two samples, every branch's action 0 except the ones set below; commands left and straight.
struct Case {
  CilOutput output;
  torch::Tensor branch = BranchIndexTensor({Command::kLeft, Command::kStraight});
  torch::Tensor targets = torch::zeros({2, kActionCount});
  torch::Tensor speed = torch::zeros({2, 1});
};

Case MakeCase() {
  Case c;
  c.output.actions = torch::zeros({2, kCommandCount, kActionCount});
  c.output.speed = torch::zeros({2, 1});
  // Sample 0, left branch: steer 0.5, throttle 0.2, brake 0; sample 1, straight branch:
  // steer -0.1, throttle 0, brake 0.4.
  c.output.actions[0][1] = torch::tensor({0.5F, 0.2F, 0.0F});
  c.output.actions[1][3] = torch::tensor({-0.1F, 0.0F, 0.4F});
  c.targets[0] = torch::tensor({0.3F, 0.2F, 0.0F});
  c.targets[1] = torch::tensor({0.1F, 0.5F, 0.0F});
  c.output.speed[0][0] = 0.6F;
  c.speed[0][0] = 0.4F;
  c.speed[1][0] = 0.1F;
  return c;
}

TEST_F(LossTest, IsTheWeightedL2OfTheSelectedBranchPlusSpeed) {
  const Case c = MakeCase();
  const LossTerms loss = ComputeLoss(c.output, c.branch, c.targets, c.speed, LossConfig{});
  // Squared errors: steer (0.2^2 + 0.2^2) / 2 = 0.04, throttle (0 + 0.5^2) / 2 = 0.125,
  // brake (0 + 0.4^2) / 2 = 0.08, speed (0.2^2 + 0.1^2) / 2 = 0.025.
  EXPECT_NEAR(loss.steer, 0.04, kTolerance);
  EXPECT_NEAR(loss.throttle, 0.125, kTolerance);
  EXPECT_NEAR(loss.brake, 0.08, kTolerance);
  EXPECT_NEAR(loss.speed, 0.025, kTolerance);
  // 0.95 (0.5 0.04 + 0.45 0.125 + 0.05 0.08) + 0.05 0.025 = 0.95 0.08025 + 0.00125 = 0.0774875
  EXPECT_NEAR(loss.total.item<double>(), 0.0774875, kTolerance);
}

TEST_F(LossTest, L1TakesAbsoluteErrors) {
  const Case c = MakeCase();
  LossConfig config;
  config.norm = LossNorm::kL1;
  const LossTerms loss = ComputeLoss(c.output, c.branch, c.targets, c.speed, config);
  // steer (0.2 + 0.2) / 2 = 0.2, throttle 0.25, brake 0.2, speed 0.15:
  // 0.95 (0.1 + 0.1125 + 0.01) + 0.05 0.15 = 0.211375 + 0.0075 = 0.218875
  EXPECT_NEAR(loss.steer, 0.2, kTolerance);
  EXPECT_NEAR(loss.speed, 0.15, kTolerance);
  EXPECT_NEAR(loss.total.item<double>(), 0.218875, kTolerance);
}

TEST_F(LossTest, AZeroSteerWeightIgnoresSteerError) {
  Case c = MakeCase();
  LossConfig config;
  config.steer_weight = 0;
  const double before = ComputeLoss(c.output, c.branch, c.targets, c.speed, config).total.item<double>();
  c.targets.select(1, kSteer).fill_(-1.0F);
  const LossTerms after = ComputeLoss(c.output, c.branch, c.targets, c.speed, config);
  EXPECT_DOUBLE_EQ(after.total.item<double>(), before);
  EXPECT_GT(after.steer, 0.5);  // the error is there, reported, but weighs nothing
  // With CIL's weight it counts.
  EXPECT_GT(ComputeLoss(c.output, c.branch, c.targets, c.speed, LossConfig{}).total.item<double>(), before);
}

TEST_F(LossTest, ASpeedWeightOfZeroIgnoresTheSpeedBranch) {
  Case c = MakeCase();
  LossConfig config;
  config.speed_weight = 0;
  const double before = ComputeLoss(c.output, c.branch, c.targets, c.speed, config).total.item<double>();
  c.output.speed.fill_(5.0F);
  EXPECT_DOUBLE_EQ(ComputeLoss(c.output, c.branch, c.targets, c.speed, config).total.item<double>(), before);
}

TEST_F(LossTest, OtherBranchesDoNotCount) {
  Case c = MakeCase();
  const double before = ComputeLoss(c.output, c.branch, c.targets, c.speed, LossConfig{}).total.item<double>();
  c.output.actions[0][0].fill_(1.0F);  // sample 0's follow-lane branch: not its command
  c.output.actions[1][2].fill_(1.0F);  // sample 1's right branch
  EXPECT_DOUBLE_EQ(ComputeLoss(c.output, c.branch, c.targets, c.speed, LossConfig{}).total.item<double>(), before);
}

TEST_F(LossTest, GradientReachesOnlyTheSelectedBranch) {
  Case c = MakeCase();
  c.output.actions.requires_grad_(true);
  ComputeLoss(c.output, c.branch, c.targets, c.speed, LossConfig{}).total.backward();
  const torch::Tensor grad = c.output.actions.grad();
  EXPECT_GT(grad[0][1].abs().sum().item<float>(), 0.0F);
  EXPECT_EQ(grad[0][0].abs().sum().item<float>(), 0.0F);
  EXPECT_EQ(grad[0][3].abs().sum().item<float>(), 0.0F);
  EXPECT_GT(grad[1][3].abs().sum().item<float>(), 0.0F);
  EXPECT_EQ(grad[1][1].abs().sum().item<float>(), 0.0F);
}

TEST_F(LossTest, RefusesTargetsOfAnotherShape) {
  const Case c = MakeCase();
  EXPECT_THAT([&] { ComputeLoss(c.output, c.branch, torch::zeros({2, 2}), c.speed, LossConfig{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("target actions [2, 2]")));
}

}  // namespace
}  // namespace svr::cil
