// svr_cil trainer: command-balanced batches, a seeded one-thread run is bit-reproducible, a
// stopped and resumed run ends where an uninterrupted one does, the output folder is not
// overwritten, the side file says how the model was trained, the YAML is strict. Tiny
// networks (width 1/16) on tiny generated datasets: each test a second or two.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cil_test_util.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"
#include "svr/cil/side_file.h"
#include "svr/cil/trainer.h"
#include "svr/cil/training_dataset.h"
#include "training_test_util.h"

namespace svr::cil {
namespace {

using ::testing::HasSubstr;

/// 1/16 of CIL's widths: 2-16 channels, 32-wide FCs; enough to train, fast on one thread.
constexpr double kTinyWidth = 0.0625;

TrainerConfig TinyConfig() {
  TrainerConfig c;
  c.network.width_multiplier = kTinyWidth;
  c.training.batch_size = 8;
  c.training.iterations = 6;
  c.training.validation_fraction = 0.25;
  c.training.validation_block_frames = 4;
  c.training.validate_every = 2;
  c.training.checkpoint_every = 2;
  c.training.progress_every = 1;
  c.training.lr_patience = 1;  // drops often: the resumed run must carry the plateau state
  c.training.seed = 42;
  return c;  // augmentation at its defaults: the resumed run must carry the sampler's generator too
}

class TrainerTest : public test::OneThreadTest {
 protected:
  void SetUp() override {
    test::OneThreadTest::SetUp();
    test::WriteDataset(scratch_.Path("data"), test::TinyRows(24));
    dataset_ = LoadTrainingDatasets({scratch_.Path("data")});
  }

  TrainResult Run(const TrainerConfig& config, const std::string& output, bool resume = false,
                  std::function<bool()> stop = {}) {
    TrainOptions options;
    options.output_dir = scratch_.Path(output);
    options.resume = resume;
    options.stop_requested = std::move(stop);
    options.progress = [this](const TrainingProgress& progress) { progress_.push_back(progress); };
    return Train(config, dataset_, options);
  }

  std::vector<std::pair<std::string, torch::Tensor>> Weights(const std::string& output) {
    CilNetwork network = LoadModel(ModelPath(scratch_.Path(output)));
    return NamedTensors(network);
  }

  static void ExpectEqualWeights(const std::vector<std::pair<std::string, torch::Tensor>>& a,
                                 const std::vector<std::pair<std::string, torch::Tensor>>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].first, b[i].first);
      EXPECT_TRUE(torch::equal(a[i].second, b[i].second)) << a[i].first;
    }
  }

  test::ScratchDir scratch_{"trainer"};
  TrainingDataset dataset_;
  std::vector<TrainingProgress> progress_;
};

TEST(BalancedSamplerTest, DrawsEqualCountsOfEachPresentCommand) {
  // 70 follow lane, 20 left, 10 straight, no right: unbalanced as recordings are.
  std::vector<std::size_t> indices;
  std::vector<Command> commands;
  for (std::size_t i = 0; i < 100; ++i) {
    indices.push_back(1000 + i);
    commands.push_back(i < 70 ? Command::kFollowLane : i < 90 ? Command::kLeft : Command::kStraight);
  }
  const BalancedSampler sampler(indices, commands);
  EXPECT_EQ(sampler.commands(), (std::vector<Command>{Command::kFollowLane, Command::kLeft, Command::kStraight}));
  std::mt19937_64 rng(3);
  const auto command_of = [&](std::size_t index) { return commands[index - 1000]; };
  // 12 = 3 x 4: exactly 4 each in every batch.
  for (std::int64_t iteration = 0; iteration < 5; ++iteration) {
    std::map<Command, int> counts;
    for (const std::size_t index : sampler.Draw(12, iteration, rng)) ++counts[command_of(index)];
    EXPECT_EQ(counts[Command::kFollowLane], 4);
    EXPECT_EQ(counts[Command::kLeft], 4);
    EXPECT_EQ(counts[Command::kStraight], 4);
    EXPECT_EQ(counts[Command::kRight], 0);
  }
  // 10 = 3 x 3 + 1: the leftover goes to each command in turn, equal over 3 iterations.
  std::map<Command, int> total;
  for (std::int64_t iteration = 0; iteration < 3; ++iteration) {
    const auto batch = sampler.Draw(10, iteration, rng);
    EXPECT_EQ(batch.size(), 10U);
    for (const std::size_t index : batch) ++total[command_of(index)];
  }
  EXPECT_EQ(total[Command::kFollowLane], 10);
  EXPECT_EQ(total[Command::kLeft], 10);
  EXPECT_EQ(total[Command::kStraight], 10);
}

TEST(BalancedSamplerTest, DrawsEverySampleOfACommandOverManyBatches) {
  const std::vector<std::size_t> indices = {0, 1, 2, 3, 4};
  const std::vector<Command> commands(5, Command::kLeft);
  const BalancedSampler sampler(indices, commands);
  std::mt19937_64 rng(1);
  std::set<std::size_t> seen;
  for (int i = 0; i < 20; ++i) {
    for (const std::size_t index : sampler.Draw(8, i, rng)) seen.insert(index);
  }
  EXPECT_EQ(seen.size(), 5U);
}

TEST_F(TrainerTest, ASeededOneThreadRunIsBitReproducible) {
  const TrainResult first = Run(TinyConfig(), "a");
  const TrainResult second = Run(TinyConfig(), "b");
  ASSERT_TRUE(first.finished);
  EXPECT_EQ(first.iterations, 6);
  EXPECT_EQ(first.validation_loss, second.validation_loss);
  ExpectEqualWeights(Weights("a"), Weights("b"));
  // The runs trained: the weights are not the seeded initialisation.
  torch::manual_seed(42);
  CilNetwork initial(TinyConfig().network);
  const auto trained = Weights("a");
  const auto untrained = NamedTensors(initial);
  bool changed = false;
  for (std::size_t i = 0; i < trained.size(); ++i) changed = changed || !torch::equal(trained[i].second, untrained[i].second);
  EXPECT_TRUE(changed);
  // Another seed, other weights.
  TrainerConfig other = TinyConfig();
  other.training.seed = 43;
  Run(other, "c");
  const auto seed43 = Weights("c");
  EXPECT_FALSE(torch::equal(seed43[0].second, trained[0].second));
}

TEST_F(TrainerTest, AStoppedAndResumedRunEndsWithTheUninterruptedWeights) {
  const TrainResult whole = Run(TinyConfig(), "whole");
  ASSERT_TRUE(whole.finished);
  // Stop after iteration 3, between checkpoints (every 2): the stop itself must checkpoint.
  int polls = 0;
  const TrainResult stopped = Run(TinyConfig(), "split", false, [&polls] { return ++polls == 3; });
  EXPECT_FALSE(stopped.finished);
  EXPECT_EQ(stopped.iterations, 3);
  EXPECT_FALSE(std::filesystem::exists(ModelPath(scratch_.Path("split"))));
  EXPECT_TRUE(std::filesystem::exists(CheckpointPath(scratch_.Path("split"))));
  const TrainResult resumed = Run(TinyConfig(), "split", true);
  ASSERT_TRUE(resumed.finished);
  EXPECT_EQ(resumed.start_iteration, 3);
  EXPECT_EQ(resumed.iterations, 6);
  EXPECT_EQ(resumed.validation_loss, whole.validation_loss);
  EXPECT_EQ(resumed.learning_rate, whole.learning_rate);
  ExpectEqualWeights(Weights("whole"), Weights("split"));
}

TEST_F(TrainerTest, ResumingAFinishedRunWithMoreIterationsContinuesIt) {
  TrainerConfig shorter = TinyConfig();
  shorter.training.iterations = 4;
  Run(shorter, "grown");
  const TrainResult more = Run(TinyConfig(), "grown", true);  // 6 iterations
  EXPECT_EQ(more.start_iteration, 4);
  Run(TinyConfig(), "straight");
  ExpectEqualWeights(Weights("grown"), Weights("straight"));
}

TEST_F(TrainerTest, RefusesToOverwriteAnEarlierRun) {
  Run(TinyConfig(), "out");
  try {
    Run(TinyConfig(), "out");
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("model.pt exists"));
    EXPECT_THAT(error.what(), HasSubstr("--resume"));
  }
}

TEST_F(TrainerTest, RefusesToResumeWithAnotherConfigurationNamingIt) {
  Run(TinyConfig(), "out");
  TrainerConfig other = TinyConfig();
  other.training.batch_size = 4;
  try {
    Run(other, "out", true);
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("'training.batch_size=8' in the checkpoint, 'training.batch_size=4' now"));
  }
}

TEST_F(TrainerTest, RefusesToResumeWithoutACheckpoint) {
  EXPECT_THROW(Run(TinyConfig(), "none", true), std::invalid_argument);
}

TEST_F(TrainerTest, TheSideFileSaysHowTheModelWasTrained) {
  const TrainResult result = Run(TinyConfig(), "out");
  const auto info = ReadTrainingInfo(SideFilePath(result.model_path));
  ASSERT_TRUE(info.has_value());
  ASSERT_EQ(info->datasets.size(), 1U);
  EXPECT_EQ(info->datasets[0].folder, scratch_.Path("data"));
  EXPECT_EQ(info->datasets[0].content_hash, DatasetContentHash(scratch_.Path("data")));
  EXPECT_EQ(info->datasets[0].samples, 24);
  EXPECT_EQ(info->iterations, 6);
  EXPECT_EQ(info->seed, 42);
  EXPECT_EQ(info->batch_size, 8);
  ASSERT_TRUE(info->validation_loss.has_value());
  EXPECT_EQ(*info->validation_loss, *result.validation_loss);
  // 24 frames in 6 blocks of 4, 0.25 x 6 rounds to 2 blocks held out.
  EXPECT_EQ(result.validation_samples, 8U);
  EXPECT_EQ(result.train_samples, 16U);
  // The model loads as the policy would load it.
  EXPECT_EQ(LoadModel(result.model_path)->config().width_multiplier, kTinyWidth);
  EXPECT_TRUE(std::filesystem::exists(BestModelPath(scratch_.Path("out"))));
}

TEST_F(TrainerTest, AModelSavedWithoutTrainingInfoReadsAsBefore) {
  torch::manual_seed(1);
  CilNetwork network(TinyConfig().network);
  const std::string path = scratch_.Path("plain.pt");
  SaveModel(network, path);
  EXPECT_FALSE(ReadTrainingInfo(SideFilePath(path)).has_value());
  EXPECT_EQ(ReadSideFile(SideFilePath(path)).width_multiplier, kTinyWidth);
  // A training section is accepted by the reader that checks the rest.
  SaveModel(network, path, MakeTrainingInfo(TinyConfig(), dataset_, 3, std::nullopt));
  EXPECT_EQ(ReadSideFile(SideFilePath(path)).width_multiplier, kTinyWidth);
  const auto info = ReadTrainingInfo(SideFilePath(path));
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->iterations, 3);
  EXPECT_FALSE(info->validation_loss.has_value());
}

TEST_F(TrainerTest, ReportsProgressWithLossesRateAndValidation) {
  Run(TinyConfig(), "out");
  ASSERT_EQ(progress_.size(), 6U);  // progress_every 1
  const TrainingProgress& last = progress_.back();
  EXPECT_EQ(last.iteration, 6);
  EXPECT_EQ(last.total_iterations, 6);
  EXPECT_DOUBLE_EQ(last.epoch, 6.0 * 8 / 16);
  EXPECT_GT(last.train.total, 0.0);
  EXPECT_GT(last.train.steer + last.train.throttle + last.train.brake + last.train.speed, 0.0);
  EXPECT_GT(last.samples_per_s, 0.0);
  EXPECT_EQ(last.eta_s, 0.0);
  EXPECT_TRUE(last.validation.has_value());
  EXPECT_FALSE(progress_[0].validation.has_value());  // validate_every 2
  EXPECT_TRUE(progress_[1].validation.has_value());
  EXPECT_TRUE(progress_[1].best);                      // the first evaluation is a best
  EXPECT_TRUE(progress_[1].checkpointed);
}

TEST_F(TrainerTest, WithoutValidationTheLearningRateStays) {
  TrainerConfig config = TinyConfig();
  config.training.validation_fraction = 0;
  const TrainResult result = Run(config, "out");
  EXPECT_EQ(result.validation_samples, 0U);
  EXPECT_FALSE(result.validation_loss.has_value());
  EXPECT_EQ(result.learning_rate, config.training.learning_rate);
}

TEST_F(TrainerTest, EpochsSetTheIterations) {
  TrainerConfig config = TinyConfig();
  config.training.epochs = 1.0;  // 16 training samples / batch 8 = 2 iterations
  EXPECT_EQ(Run(config, "out").iterations, 2);
}

TEST(TrainerConfigTest, ReadsTheSectionsAndRejectsUnknownKeys) {
  const ConfigNode root = ConfigNode::FromString(
      "network: {width_multiplier: 0.25}\n"
      "loss: {norm: l1}\n"
      "training:\n"
      "  batch_size: 60\n"
      "  learning_rate: 0.001\n"
      "  epochs: 2.5\n"
      "  lr_patience: 5\n"
      "  seed: 9\n"
      "  augmentation: {enabled: false}\n",
      "train.yaml");
  const TrainerConfig c = TrainerConfig::FromConfig(root);
  EXPECT_EQ(c.network.width_multiplier, 0.25);
  EXPECT_EQ(c.loss.norm, LossNorm::kL1);
  EXPECT_EQ(c.training.batch_size, 60);
  EXPECT_EQ(c.training.learning_rate, 0.001);
  EXPECT_EQ(c.training.epochs, 2.5);
  EXPECT_EQ(c.training.TotalIterations(1000), 42);  // ceil(2.5 x 1000 / 60)
  EXPECT_EQ(c.training.seed, 9);
  EXPECT_FALSE(c.training.augmentation.enabled);

  const ConfigNode typo = ConfigNode::FromString("training: {batch_sise: 60}\n", "train.yaml");
  try {
    TrainerConfig::FromConfig(typo);
    FAIL() << "no error";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.what(), HasSubstr("batch_sise"));
    EXPECT_THAT(error.what(), HasSubstr("batch_size"));  // the near miss
  }
}

TEST(TrainerConfigTest, RefusesIterationsAndEpochsTogether) {
  const ConfigNode root = ConfigNode::FromString("training: {iterations: 10, epochs: 1}\n", "train.yaml");
  EXPECT_THROW(TrainerConfig::FromConfig(root), ConfigError);
}

/// The file at @p path below the source tree, whole.
std::string SourceFile(const std::string& path) {
  std::ifstream in(std::string(SVR_SOURCE_DIR) + "/" + path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(TrainerConfigTest, TheShippedConfigShowsEveryKeyAtItsDefaultButTheWidth) {
  ConfigNode root = ConfigNode::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/train.yaml");
  root.RecordReads();
  const TrainerConfig shipped = TrainerConfig::FromConfig(root);
  EXPECT_EQ(shipped.network.width_multiplier, 0.25);
  // Every key the reader reads is in the file (none left to a default the file does not show)
  // and in the README's parameter list.
  const std::string readme = SourceFile("common/cil/README.md");
  const std::vector<ParameterRead> reads = root.Reads();
  EXPECT_EQ(reads.size(), 44U);  // 8 network + 6 loss + 14 training (epochs excluded) + 16 augmentation
  for (const ParameterRead& read : reads) {
    ASSERT_FALSE(read.values.empty()) << read.key << " is not in deploy/config/train.yaml";
    // The file shows the defaults (CIL's), but for the network's width.
    if (read.key != "network.width_multiplier" && read.default_value) {
      EXPECT_EQ(read.values[0], *read.default_value) << read.key;
    }
    EXPECT_NE(readme.find("`" + read.key + "`"), std::string::npos) << read.key << " is not in common/cil/README.md";
  }
}

TEST(TrainerConfigTest, DefaultsAreCils) {
  const TrainingConfig c;
  EXPECT_EQ(c.batch_size, 120);
  EXPECT_EQ(c.learning_rate, 2e-4);
  EXPECT_EQ(c.adam_beta1, 0.7);
  EXPECT_EQ(c.adam_beta2, 0.85);
  EXPECT_EQ(c.lr_drop_factor, 0.5);
  EXPECT_EQ(c.validation_fraction, 0.1);
}

}  // namespace
}  // namespace svr::cil
