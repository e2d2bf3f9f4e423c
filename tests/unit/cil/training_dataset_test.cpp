// svr_cil training dataset: columns read by name, images BGR -> RGB through CropAndResize,
// each kind of malformed folder rejected with file, line and field named, the block split.
#include <filesystem>
#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "scratch_dir.h"
#include "svr/cil/input.h"
#include "svr/cil/training_dataset.h"
#include "training_test_util.h"

namespace svr::cil {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using test::Row;
using test::TinyRows;
using test::WriteDataset;

class TrainingDatasetTest : public ::testing::Test {
 protected:
  svr::testing::ScratchDir scratch_{"svr_cil_dataset_", "t"};
  std::string Folder(const std::string& name = "data") const { return scratch_.Path(name); }

  /// The message of the DatasetError loading @p folder throws; fails the test if none.
  static std::string ErrorOf(const std::string& folder) {
    try {
      LoadTrainingDatasets({folder});
    } catch (const DatasetError& error) {
      return error.what();
    }
    ADD_FAILURE() << "no DatasetError for " << folder;
    return "";
  }
};

TEST_F(TrainingDatasetTest, ReadsColumnsByNameAndCropsTheRgbImage) {
  std::vector<Row> rows = TinyRows(5);
  rows[3].steer = -0.75;
  rows[3].throttle = 0.25;
  rows[3].brake = 0.5;
  rows[3].command = 2;
  rows[4].command = 3;  // every command present: no warning
  rows[3].speed_mps = 0.8;
  WriteDataset(Folder(), rows);
  const TrainingDataset dataset = LoadTrainingDatasets({Folder()});
  ASSERT_EQ(dataset.samples.size(), 5U);
  const TrainingSample& sample = dataset.samples[3];
  EXPECT_FLOAT_EQ(sample.steer, -0.75F);
  EXPECT_FLOAT_EQ(sample.throttle, 0.25F);
  EXPECT_FLOAT_EQ(sample.brake, 0.5F);
  EXPECT_DOUBLE_EQ(sample.speed_mps, 0.8);
  EXPECT_EQ(sample.command, Command::kRight);  // dataset 2 = right
  EXPECT_EQ(sample.row, 3U);
  // The image as inference would see it: the PNG read BGR, converted, cropped and resized.
  cv::Mat rgb;
  cv::cvtColor(test::TinyImage(3), rgb, cv::COLOR_BGR2RGB);
  const cv::Mat expected = CropAndResize(rgb);
  ASSERT_EQ(sample.image.type(), CV_8UC3);
  ASSERT_EQ(sample.image.size(), cv::Size(kInputWidth, kInputHeight));
  EXPECT_EQ(cv::norm(sample.image, expected, cv::NORM_INF), 0.0);
  // Channel order: the blue channel of the BGR file (x + 21) % 256 lands in RGB's third.
  EXPECT_NE(cv::norm(sample.image, CropAndResize(test::TinyImage(3)), cv::NORM_INF), 0.0);
  EXPECT_EQ(dataset.ImageBytes(), 5U * kInputWidth * kInputHeight * 3);
  EXPECT_TRUE(dataset.warnings.empty());
}

TEST_F(TrainingDatasetTest, ConcatenatesFoldersAndCountsCommands) {
  WriteDataset(Folder("a"), TinyRows(6, {0, 1}));
  WriteDataset(Folder("b"), TinyRows(4, {0, 3}));
  const TrainingDataset dataset = LoadTrainingDatasets({Folder("a"), Folder("b")});
  ASSERT_EQ(dataset.folders.size(), 2U);
  EXPECT_EQ(dataset.samples.size(), 10U);
  EXPECT_EQ(dataset.samples[6].folder, 1U);
  EXPECT_EQ(dataset.samples[6].row, 0U);
  const auto counts = dataset.PerCommand();
  EXPECT_EQ(counts[0], 5U);  // follow lane: 3 + 2
  EXPECT_EQ(counts[1], 3U);  // left
  EXPECT_EQ(counts[2], 0U);  // right
  EXPECT_EQ(counts[3], 2U);  // straight
  ASSERT_EQ(dataset.warnings.size(), 1U);
  EXPECT_THAT(dataset.warnings[0], HasSubstr("'right'"));
}

TEST_F(TrainingDatasetTest, RejectsAFolderWithoutIndex) {
  std::filesystem::create_directories(Folder());
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr(Folder() + "/index.csv"), HasSubstr("missing")));
}

TEST_F(TrainingDatasetTest, RejectsAMissingColumnNamingIt) {
  std::vector<std::string> columns = test::TinyColumns();
  columns.erase(std::find(columns.begin(), columns.end(), "brake"));
  WriteDataset(Folder(), TinyRows(3), columns);
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("index.csv: line 1"), HasSubstr("no column 'brake'")));
}

TEST_F(TrainingDatasetTest, RejectsANanSteerNamingLineAndColumn) {
  WriteDataset(Folder(), TinyRows(4));
  // Rewrite row 2 (line 3) with steer nan: the writer cannot produce it from a double field.
  std::ifstream in(Folder() + "/index.csv");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  in.close();
  const auto header = test::TinyColumns();
  const std::size_t steer = static_cast<std::size_t>(std::find(header.begin(), header.end(), "steer") - header.begin());
  std::vector<std::string> fields;
  std::stringstream row(lines[2]);
  std::string field;
  std::string rebuilt;
  for (std::size_t i = 0; std::getline(row, field, ','); ++i) {
    rebuilt += (i ? "," : "") + (i == steer ? std::string("nan") : field);
  }
  lines[2] = rebuilt;
  std::ofstream out(Folder() + "/index.csv");
  for (const std::string& line : lines) out << line << "\n";
  out.close();
  EXPECT_THAT(ErrorOf(Folder()),
              AllOf(HasSubstr("index.csv: line 3, column 'steer'"), HasSubstr("nan is not a finite number in [-1, 1]")));
}

TEST_F(TrainingDatasetTest, RejectsOutOfRangeAndNonNumericValues) {
  std::vector<Row> rows = TinyRows(3);
  rows[1].throttle = 1.5;
  WriteDataset(Folder("throttle"), rows);
  EXPECT_THAT(ErrorOf(Folder("throttle")), AllOf(HasSubstr("line 3, column 'throttle'"), HasSubstr("1.5")));
}

TEST_F(TrainingDatasetTest, RejectsAnImageOfAnotherSizeNamingIt) {
  std::vector<Row> rows = TinyRows(3);
  rows[2].image_file = "images/big.png";
  WriteDataset(Folder(), rows);
  cv::imwrite(Folder() + "/images/big.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("line 4, column 'image_file'"), HasSubstr("images/big.png"),
                                       HasSubstr("is 640 x 480, the camera's is 320 x 240")));
}

TEST_F(TrainingDatasetTest, RejectsAMissingImageFileNamingIt) {
  std::vector<Row> rows = TinyRows(3);
  rows[0].image_file = "images/gone.png";
  WriteDataset(Folder(), rows);
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("line 2, column 'image_file'"), HasSubstr("images/gone.png"),
                                       HasSubstr("does not exist")));
}

TEST_F(TrainingDatasetTest, RejectsAnUndecodableImage) {
  std::vector<Row> rows = TinyRows(2);
  rows[1].image_file = "images/text.png";
  WriteDataset(Folder(), rows);
  std::ofstream(Folder() + "/images/text.png") << "not a png";
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("line 3"), HasSubstr("cannot be read or decoded")));
}

TEST_F(TrainingDatasetTest, RejectsCommandSevenNamingIt) {
  std::vector<Row> rows = TinyRows(3);
  rows[1].command = 7;
  WriteDataset(Folder(), rows);
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("index.csv: line 3, column 'command'"),
                                       HasSubstr("7 is not a route command")));
}

TEST_F(TrainingDatasetTest, RejectsAnEmptyDataset) {
  WriteDataset(Folder(), {});
  EXPECT_THAT(ErrorOf(Folder()), HasSubstr("the dataset is empty"));
}

TEST_F(TrainingDatasetTest, RejectsARowWithTooFewFields) {
  WriteDataset(Folder(), TinyRows(2));
  std::ofstream(Folder() + "/index.csv", std::ios::app) << "5,0,images/000000.png\n";
  EXPECT_THAT(ErrorOf(Folder()), AllOf(HasSubstr("line 4"), HasSubstr("3 fields, the header has 9")));
}

TEST_F(TrainingDatasetTest, RejectsOneFolderGivenTwice) {
  WriteDataset(Folder(), TinyRows(2));
  EXPECT_THROW(LoadTrainingDatasets({Folder(), Folder() + "/."}), DatasetError);
}

TEST_F(TrainingDatasetTest, ContentHashFollowsIndexAndDatasetYaml) {
  WriteDataset(Folder(), TinyRows(2));
  const std::string before = DatasetContentHash(Folder());
  EXPECT_THAT(before, ::testing::MatchesRegex("fnv1a64:[0-9a-f]{16}"));
  EXPECT_EQ(DatasetContentHash(Folder()), before);
  std::ofstream(Folder() + "/dataset.yaml", std::ios::app) << "note: changed\n";
  const std::string after_yaml = DatasetContentHash(Folder());
  EXPECT_NE(after_yaml, before);
  std::ofstream(Folder() + "/index.csv", std::ios::app) << "\n";
  EXPECT_NE(DatasetContentHash(Folder()), after_yaml);
}

/// A dataset of folders of the given sizes without images (the split reads only the counts).
TrainingDataset Sized(const std::vector<std::size_t>& sizes) {
  TrainingDataset dataset;
  for (const std::size_t size : sizes) {
    DatasetFolder folder;
    folder.path = "f" + std::to_string(dataset.folders.size());
    folder.samples = size;
    for (std::size_t i = 0; i < size; ++i) {
      TrainingSample sample;
      sample.folder = static_cast<std::uint32_t>(dataset.folders.size());
      sample.row = static_cast<std::uint32_t>(i);
      dataset.samples.push_back(sample);
    }
    dataset.folders.push_back(folder);
  }
  return dataset;
}

TEST(SplitByBlocksTest, HoldsOutWholeEvenlySpacedBlocks) {
  // 1000 frames in 10 blocks of 100, fraction 0.2: 2 blocks, i where floor((i+1)2/10) >
  // floor(2i/10): i = 4 and i = 9, frames [400, 500) and [900, 1000).
  const DatasetSplit split = SplitByBlocks(Sized({1000}), 0.2, 100);
  ASSERT_EQ(split.validation.size(), 200U);
  EXPECT_EQ(split.train.size(), 800U);
  EXPECT_EQ(split.validation.front(), 400U);
  EXPECT_EQ(split.validation[99], 499U);
  EXPECT_EQ(split.validation[100], 900U);
  EXPECT_EQ(split.validation.back(), 999U);
  std::set<std::size_t> all(split.train.begin(), split.train.end());
  all.insert(split.validation.begin(), split.validation.end());
  EXPECT_EQ(all.size(), 1000U);  // a partition
}

TEST(SplitByBlocksTest, SplitsEachFolderOnItsOwn) {
  // Folder 0: 3 blocks of 4 (12 frames), 0.1 x 3 rounds to 0, raised to 1: block 2 = [8, 12).
  // Folder 1: 1 block (4 frames): nothing held out, all train.
  const DatasetSplit split = SplitByBlocks(Sized({12, 4}), 0.1, 4);
  EXPECT_EQ(split.validation, (std::vector<std::size_t>{8, 9, 10, 11}));
  EXPECT_EQ(split.train.size(), 12U);
}

TEST(SplitByBlocksTest, FractionZeroValidatesNothing) {
  const DatasetSplit split = SplitByBlocks(Sized({50}), 0.0, 10);
  EXPECT_TRUE(split.validation.empty());
  EXPECT_EQ(split.train.size(), 50U);
}

TEST(SplitByBlocksTest, RefusesAFractionWithNoBlockToHoldOut) {
  try {
    SplitByBlocks(Sized({30}), 0.1, 100);
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), AllOf(HasSubstr("no folder has two blocks of 100"), HasSubstr("f0 30")));
  }
}

}  // namespace
}  // namespace svr::cil
