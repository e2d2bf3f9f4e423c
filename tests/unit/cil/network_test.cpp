// CilNetwork (svr/cil/network.h): output shapes and ranges of the full and the reduced
// network, parameter names and counts, branch selection per command, one Adam step lowering
// the loss, and a seeded one-thread training run reproducible to the bit.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cil_test_util.h"
#include "svr/cil/loss.h"
#include "svr/cil/network.h"

namespace svr::cil {
namespace {

using test::Batch;
using test::OneThreadTest;
using test::RandomBatch;
using test::Reduced;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using CilNetworkTest = OneThreadTest;

void ExpectOutputShapes(const NetworkConfig& config, int batch_size) {
  CilNetwork network(config);
  network->eval();
  const Batch batch = RandomBatch(batch_size, 1);
  const torch::NoGradGuard no_grad;
  const CilOutput output = network->forward(batch.image, batch.speed);
  EXPECT_EQ(output.actions.sizes().vec(), (std::vector<std::int64_t>{batch_size, kCommandCount, kActionCount}));
  EXPECT_EQ(output.speed.sizes().vec(), (std::vector<std::int64_t>{batch_size, 1}));
  // Steer (tanh) in [-1, 1], throttle and brake (sigmoid) in [0, 1].
  const torch::Tensor steer = output.actions.select(2, kSteer);
  const torch::Tensor pedals = output.actions.narrow(2, kThrottle, 2);
  EXPECT_LE(steer.abs().max().item<float>(), 1.0F);
  EXPECT_GE(pedals.min().item<float>(), 0.0F);
  EXPECT_LE(pedals.max().item<float>(), 1.0F);
}

TEST_F(CilNetworkTest, FullNetworkOutputsEveryBranchAndTheSpeed) { ExpectOutputShapes(NetworkConfig{}, 2); }

TEST_F(CilNetworkTest, ReducedNetworkOutputsEveryBranchAndTheSpeed) { ExpectOutputShapes(Reduced(), 5); }

TEST_F(CilNetworkTest, HasTheParametersItsConfigCounts) {
  CilNetwork full{NetworkConfig{}};
  EXPECT_EQ(ParameterCount(full), ParameterCount(NetworkConfig{}));
  CilNetwork reduced{Reduced()};
  EXPECT_EQ(ParameterCount(reduced), ParameterCount(Reduced()));
}

TEST_F(CilNetworkTest, NamesItsTensorsAfterTheLayers) {
  CilNetwork network{Reduced()};
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const auto& [name, tensor] : NamedTensors(network)) shapes[name] = tensor.sizes().vec();
  for (const char* expected : {"conv1.weight", "conv8.bias", "bn8.weight", "image_fc1.weight", "speed_fc2.bias",
                               "join_fc.weight", "branch_follow_lane.fc1.weight", "branch_straight.out.bias",
                               "branch_speed.out.weight", "bn3.running_mean", "bn3.running_var"}) {
    EXPECT_EQ(shapes.count(expected), 1U) << expected;
  }
  EXPECT_EQ(shapes["conv1.weight"], (std::vector<std::int64_t>{8, 3, 5, 5}));
  EXPECT_EQ(shapes["image_fc1.weight"], (std::vector<std::int64_t>{128, 2048}));  // 64 channels x 2 x 16
  EXPECT_EQ(shapes["branch_left.out.weight"], (std::vector<std::int64_t>{3, 64}));
  EXPECT_EQ(shapes["branch_speed.fc1.weight"], (std::vector<std::int64_t>{64, 128}));  // from the image features
}

TEST_F(CilNetworkTest, RefusesInputsOfAnotherShape) {
  CilNetwork network{Reduced()};
  EXPECT_THAT([&] { network->forward(torch::rand({1, 3, 44, 100}), torch::rand({1, 1})); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("[1, 3, 44, 100]")));
  EXPECT_THAT([&] { network->forward(torch::rand({2, 3, 88, 200}), torch::rand({3, 1})); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("speed batch has shape [3, 1]")));
}

TEST_F(CilNetworkTest, SelectBranchPicksEachSamplesCommand) {
  const torch::Tensor actions = torch::arange(2 * kCommandCount * kActionCount, torch::kFloat)
                                    .view({2, kCommandCount, kActionCount});
  const torch::Tensor selected = SelectBranch(actions, BranchIndexTensor({Command::kRight, Command::kFollowLane}));
  EXPECT_TRUE(torch::equal(selected[0], actions[0][2]));
  EXPECT_TRUE(torch::equal(selected[1], actions[1][0]));
  EXPECT_THROW(SelectBranch(actions, BranchIndexTensor({Command::kLeft})), std::invalid_argument);
}

TEST_F(CilNetworkTest, ABranchsWeightsChangeOnlyItsCommandsOutputs) {
  CilNetwork network{Reduced()};
  network->eval();
  const Batch batch = RandomBatch(8, 2);  // commands follow, left, right, straight, twice
  const torch::NoGradGuard no_grad;
  const torch::Tensor before = SelectBranch(network->forward(batch.image, batch.speed).actions, batch.branch);
  for (auto& item : network->named_parameters()) {
    if (item.key().rfind("branch_left.", 0) == 0) item.value().add_(0.5);
  }
  const CilOutput output = network->forward(batch.image, batch.speed);
  const torch::Tensor after = SelectBranch(output.actions, batch.branch);
  for (int b = 0; b < 8; ++b) {
    const bool left = batch.commands[static_cast<std::size_t>(b)] == Command::kLeft;
    EXPECT_EQ(torch::equal(before[b], after[b]), !left) << "sample " << b << " " << ToString(batch.commands[static_cast<std::size_t>(b)]);
  }
}

TEST_F(CilNetworkTest, OneAdamStepLowersTheLossOnAFixedBatch) {
  NetworkConfig config = Reduced();
  // No dropout: the two losses then differ by the step alone.
  config.image_fc_dropout = config.speed_fc_dropout = config.join_fc_dropout = config.branch_fc1_dropout = 0.0;
  torch::manual_seed(3);
  CilNetwork network(config);
  network->train();
  const Batch batch = RandomBatch(16, 4);
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(1e-3));
  const LossConfig loss_config;
  const LossTerms first = ComputeLoss(network->forward(batch.image, batch.speed), batch.branch, batch.actions,
                                      batch.speed, loss_config);
  adam.zero_grad();
  first.total.backward();
  adam.step();
  const LossTerms second = ComputeLoss(network->forward(batch.image, batch.speed), batch.branch, batch.actions,
                                       batch.speed, loss_config);
  EXPECT_LT(second.total.item<double>(), first.total.item<double>());
}

/// Parameters and buffers after @p steps Adam steps from seed 11, dropout on.
std::vector<torch::Tensor> TrainFromSeed(int steps) {
  torch::manual_seed(11);
  CilNetwork network{Reduced()};
  network->train();
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(2e-4));
  const Batch batch = RandomBatch(8, 12);
  for (int step = 0; step < steps; ++step) {
    const LossTerms loss =
        ComputeLoss(network->forward(batch.image, batch.speed), batch.branch, batch.actions, batch.speed, {});
    adam.zero_grad();
    loss.total.backward();
    adam.step();
  }
  std::vector<torch::Tensor> tensors;
  for (const auto& [name, tensor] : NamedTensors(network)) tensors.push_back(tensor.detach().clone());
  return tensors;
}

TEST_F(CilNetworkTest, SeededOneThreadTrainingIsBitReproducible) {
  const std::vector<torch::Tensor> first = TrainFromSeed(3);
  const std::vector<torch::Tensor> second = TrainFromSeed(3);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(torch::equal(first[i], second[i])) << "tensor " << i;
  // The steps did change the network (the comparison is not of two untrained networks).
  const std::vector<torch::Tensor> untrained = TrainFromSeed(0);
  bool changed = false;
  for (std::size_t i = 0; i < first.size(); ++i) changed = changed || !torch::equal(first[i], untrained[i]);
  EXPECT_TRUE(changed);
}

}  // namespace
}  // namespace svr::cil
