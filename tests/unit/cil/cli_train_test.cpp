// `svr train` as a user runs it (the svr executable in a shell): a tiny generated dataset in,
// model.pt + side file out, and exit code 2 with a message for each kind of bad request.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scratch_dir.h"
#include "test_process.h"
#include "training_test_util.h"

namespace {

using ::testing::HasSubstr;
using svr::testing::RunCommand;

const std::string kSvr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";

class CliTrain : public ::testing::Test {
 protected:
  void SetUp() override {
    svr::cil::test::WriteDataset(Path("a"), svr::cil::test::TinyRows(12, {0, 1}));
    svr::cil::test::WriteDataset(Path("b"), svr::cil::test::TinyRows(12, {2, 3}));
    // Tiny and quick: width 1/16, batch 8, 3 iterations, validation by blocks of 4 frames.
    std::ofstream(Path("tiny.yaml")) << "network: {width_multiplier: 0.0625}\n"
                                        "training:\n"
                                        "  batch_size: 8\n"
                                        "  iterations: 3\n"
                                        "  validation_block_frames: 4\n"
                                        "  validation_fraction: 0.25\n"
                                        "  validate_every: 3\n"
                                        "  progress_every: 1\n";
  }

  svr::testing::CommandResult Svr(const std::string& arguments) { return RunCommand(kSvr + " train " + arguments); }
  std::string Path(const std::string& name) const { return scratch_.Path(name); }
  std::string Data() const { return " --data " + Path("a") + " --data " + Path("b"); }

  svr::testing::ScratchDir scratch_{"svr_cli_train_", "t"};
};

TEST_F(CliTrain, TrainsOnTwoFoldersAndWritesTheModel) {
  const auto result = Svr(Data() + " --output " + Path("out") + " --config " + Path("tiny.yaml") + " --seed 5 --export-npy " +
                          Path("npy"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("iter 3/3"));
  EXPECT_THAT(result.output, HasSubstr("samples/s"));
  EXPECT_THAT(result.output, HasSubstr("val "));
  EXPECT_THAT(result.output, HasSubstr("16 training and 8 validation frames"));  // 2 of 3 blocks per folder train
  EXPECT_TRUE(std::filesystem::exists(Path("out/model.pt")));
  EXPECT_TRUE(std::filesystem::exists(Path("npy/index.json")));
  std::ifstream side(Path("out/model.pt.json"));
  const std::string json((std::istreambuf_iterator<char>(side)), std::istreambuf_iterator<char>());
  EXPECT_THAT(json, HasSubstr("\"seed\": 5"));
  EXPECT_THAT(json, HasSubstr(Path("b")));

  // A finished model is not overwritten without --resume; with it, more iterations continue.
  const auto again = Svr(Data() + " --output " + Path("out") + " --config " + Path("tiny.yaml") + " --seed 5");
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_THAT(again.output, HasSubstr("--resume"));
  const auto resumed = Svr(Data() + " --output " + Path("out") + " --config " + Path("tiny.yaml") +
                           " --seed 5 --resume --iterations 4");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("iter 4/4"));
  // Another seed does not fit the checkpoint.
  const auto other_seed = Svr(Data() + " --output " + Path("out") + " --config " + Path("tiny.yaml") +
                              " --seed 6 --resume --iterations 5");
  EXPECT_EQ(other_seed.exit_code, 2) << other_seed.output;
  EXPECT_THAT(other_seed.output, HasSubstr("training.seed=5"));
}

TEST_F(CliTrain, BadUsageExitsTwoWithAMessage) {
  const auto no_data = Svr("--output " + Path("out"));
  EXPECT_EQ(no_data.exit_code, 2);
  EXPECT_THAT(no_data.output, HasSubstr("--data"));
  const auto no_output = Svr(Data());
  EXPECT_EQ(no_output.exit_code, 2);
  EXPECT_THAT(no_output.output, HasSubstr("--output"));
  const auto bad_threads = Svr(Data() + " --output " + Path("out") + " --threads 0");
  EXPECT_EQ(bad_threads.exit_code, 2);
  const auto missing_config = Svr(Data() + " --output " + Path("out") + " --config " + Path("none.yaml"));
  EXPECT_EQ(missing_config.exit_code, 2);
  const auto resume_nothing = Svr(Data() + " --output " + Path("out") + " --resume");
  EXPECT_EQ(resume_nothing.exit_code, 2);
  EXPECT_THAT(resume_nothing.output, HasSubstr("checkpoint.pt does not exist"));
  EXPECT_FALSE(std::filesystem::exists(Path("out/model.pt")));
}

TEST_F(CliTrain, ABadConfigOrDatasetExitsTwoNamingIt) {
  std::ofstream(Path("typo.yaml")) << "training: {learning_rat: 0.1}\n";
  const auto typo = Svr(Data() + " --output " + Path("out") + " --config " + Path("typo.yaml"));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_THAT(typo.output, HasSubstr("learning_rat"));
  std::vector<svr::cil::test::Row> rows = svr::cil::test::TinyRows(3);
  rows[1].command = 7;
  svr::cil::test::WriteDataset(Path("bad"), rows);
  const auto bad = Svr("--data " + Path("bad") + " --output " + Path("out") + " --config " + Path("tiny.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("line 3, column 'command'"));
  const auto missing = Svr("--data " + Path("nowhere") + " --output " + Path("out"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("nowhere"));
}

}  // namespace
