#pragma once

// Shared by the torch tests of svr_cil: the reduced network's config, a seeded batch, a
// scratch folder.

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "svr/cil/command.h"
#include "svr/cil/network.h"
#include "svr/cil/network_config.h"

#include "scratch_dir.h"

namespace svr::cil::test {

/// The reduced network (quarter width), what the tests train and save: fast on one thread.
inline NetworkConfig Reduced() {
  NetworkConfig config;
  config.width_multiplier = 0.25;
  return config;
}

/// Every torch test runs on one thread: reproducible and fair to the other tests running.
class OneThreadTest : public ::testing::Test {
 protected:
  void SetUp() override { torch::set_num_threads(1); }
};

/// A batch of @p size samples drawn from torch's generator seeded with @p seed: images and
/// speeds uniform in [0, 1], expert actions in range, commands cycling through all four.
struct Batch {
  torch::Tensor image;
  torch::Tensor speed;
  torch::Tensor branch;
  torch::Tensor actions;
  std::vector<Command> commands;
};

inline Batch RandomBatch(int size, std::uint64_t seed) {
  torch::manual_seed(seed);
  Batch batch;
  batch.image = torch::rand({size, 3, 88, 200});
  batch.speed = torch::rand({size, 1});
  batch.actions = torch::cat({torch::rand({size, 1}) * 2 - 1, torch::rand({size, 2})}, 1);
  for (int b = 0; b < size; ++b) batch.commands.push_back(kCommands[static_cast<std::size_t>(b % kCommandCount)]);
  batch.branch = BranchIndexTensor(batch.commands);
  return batch;
}

/// A scratch folder for one test (tests/support/scratch_dir.h) named after this suite.
class ScratchDir : public svr::testing::ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) : svr::testing::ScratchDir("svr_cil_", tag) {}
};

}  // namespace svr::cil::test
