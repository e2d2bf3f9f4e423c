// The NC-Net structure on small grids: correlation of L2-normalised descriptors, soft mutual
// nearest neighbours, the symmetric 4-D consensus filter, extraction in both directions.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "svr/synthesis/nc_matcher.h"

namespace svr::synthesis {
namespace {

Correlation4D Grid(int rows, int cols) {
  Correlation4D c;
  c.a_rows = c.b_rows = rows;
  c.a_cols = c.b_cols = cols;
  c.values.assign(static_cast<std::size_t>(rows * cols) * (rows * cols), 0.0F);
  return c;
}

TEST(DenseDescriptors, AreUnitLengthOnTexturedCellsAndAbsentOnFlatOnes) {
  cv::Mat gray(80, 120, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(3);
  cv::Mat texture(80, 60, CV_8UC1);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  texture.copyTo(gray(cv::Rect(0, 0, 60, 80)));  // left half textured, right half flat
  const DenseDescriptors d = ComputeDenseDescriptors(gray, NcConfig{});
  ASSERT_EQ(d.rows, 8);
  ASSERT_EQ(d.cols, 12);
  EXPECT_EQ(d.values.rows, 96);
  EXPECT_TRUE(d.valid[0]);
  EXPECT_NEAR(cv::norm(d.values.row(0)), 1.0, 1e-5);
  EXPECT_FALSE(d.valid[11]);  // top right: flat
  EXPECT_EQ(cv::norm(d.values.row(11)), 0.0);
}

TEST(DenseDescriptors, AreInvariantToExposureAndContrast) {
  cv::Mat gray(80, 120, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(gray, cv::RNG::UNIFORM, 40, 200);
  cv::Mat darker;
  gray.convertTo(darker, CV_8U, 0.6, 10);  // gain 0.6, offset 10
  const DenseDescriptors a = ComputeDenseDescriptors(gray, NcConfig{});
  const DenseDescriptors b = ComputeDenseDescriptors(darker, NcConfig{});
  double mean_dot = 0;
  for (int i = 0; i < a.values.rows; ++i) mean_dot += a.values.row(i).dot(b.values.row(i));
  mean_dot /= a.values.rows;
  EXPECT_GT(mean_dot, 0.98);
}

TEST(DenseDescriptors, RejectBadImages) {
  EXPECT_THAT([] { ComputeDenseDescriptors(cv::Mat(), NcConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("image is empty")));
  EXPECT_THAT([] { ComputeDenseDescriptors(cv::Mat(15, 100, CV_8UC1), NcConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("a 100x15 image has fewer than 2 x 2 cells of 10 px")));
  EXPECT_THAT([] { ComputeDenseDescriptors(cv::Mat(100, 100, CV_32FC1), NcConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("image must be CV_8UC1, got CV_32FC1")));
}

MotionRoi BoxRoi(float x0, float y0, float x1, float y1) {
  MotionRoi roi;
  roi.center = {(x0 + x1) / 2, (y0 + y1) / 2};
  roi.width_px = x1 - x0;
  roi.height_px = y1 - y0;
  roi.corners = {cv::Point2f(x0, y1), cv::Point2f(x1, y1), cv::Point2f(x1, y0), cv::Point2f(x0, y0)};
  return roi;
}

TEST(WindowsForRoi, CoverTheRoiPlusConsensusSupportAndTheVirtualSideTheMargin) {
  // Cells of 10 px have centres at 10 c + 5. The RoI box x in [100, 200], y in [50, 150];
  // real side grown by the consensus radius (1 cell = 10 px): x in [90, 210] -> centres of
  // cols 9..20, y in [40, 160] -> rows 4..15; virtual side grown by 10 + 30 px: x in [60, 240]
  // -> cols 6..23, y in [10, 190] -> rows 1..18.
  const RoiWindows w = WindowsForRoi(BoxRoi(100, 50, 200, 150), 24, 32, NcConfig{});
  EXPECT_EQ(w.real_cells.col0, 9);
  EXPECT_EQ(w.real_cells.cols, 12);
  EXPECT_EQ(w.real_cells.row0, 4);
  EXPECT_EQ(w.real_cells.rows, 12);
  EXPECT_EQ(w.virtual_cells.col0, 6);
  EXPECT_EQ(w.virtual_cells.cols, 18);
  EXPECT_EQ(w.virtual_cells.row0, 1);
  EXPECT_EQ(w.virtual_cells.rows, 18);
}

TEST(WindowsForRoi, AreClippedToTheGrid) {
  // y in [150, 260] grown to [140, 270]: rows 14..26, clipped to the last row 23.
  const RoiWindows w = WindowsForRoi(BoxRoi(-50, 150, 60, 260), 24, 32, NcConfig{});
  EXPECT_EQ(w.real_cells.row0, 14);
  EXPECT_EQ(w.real_cells.rows, 10);
  EXPECT_EQ(w.real_cells.col0, 0);
  EXPECT_EQ(w.real_cells.cols, 7);  // x up to 70: centres 5..65
}

TEST(CropDescriptors, KeepsTheWindowsCellsInRowMajorOrder) {
  DenseDescriptors d;
  d.rows = 3;
  d.cols = 4;
  d.values = cv::Mat(12, 2, CV_32F);
  for (int i = 0; i < 12; ++i) d.values.at<float>(i, 0) = static_cast<float>(i);
  d.valid.assign(12, true);
  d.valid[6] = false;
  const DenseDescriptors c = CropDescriptors(d, CellWindow{1, 1, 2, 2});
  ASSERT_EQ(c.rows, 2);
  ASSERT_EQ(c.cols, 2);
  // Cells (1, 1), (1, 2), (2, 1), (2, 2) of the 3 x 4 grid: indices 5, 6, 9, 10.
  EXPECT_EQ(c.values.at<float>(0, 0), 5);
  EXPECT_EQ(c.values.at<float>(1, 0), 6);
  EXPECT_EQ(c.values.at<float>(2, 0), 9);
  EXPECT_EQ(c.values.at<float>(3, 0), 10);
  EXPECT_TRUE(c.valid[0]);
  EXPECT_FALSE(c.valid[1]);
}

TEST(Correlate, IsTheClampedDotProductOfEveryCellPair) {
  DenseDescriptors a;
  a.rows = 1;
  a.cols = 2;
  a.values = (cv::Mat_<float>(2, 2) << 1, 0, 0, 1);
  DenseDescriptors b = a;
  b.values = (cv::Mat_<float>(2, 2) << 0.6F, 0.8F, -1, 0);
  const Correlation4D c = Correlate(a, b);
  EXPECT_FLOAT_EQ(c.at(0, 0), 0.6F);
  EXPECT_FLOAT_EQ(c.at(0, 1), 0.0F);  // -1 clamped
  EXPECT_FLOAT_EQ(c.at(1, 0), 0.8F);
  EXPECT_FLOAT_EQ(c.at(1, 1), 0.0F);
}

TEST(SoftMutualNearestNeighbour, KeepsMutualBestsAndDampsTheRest) {
  Correlation4D c = Grid(1, 2);
  // a0 likes b0 (0.9) and b1 (0.8); a1 likes b1 (0.4). b1's best is a0.
  c.at(0, 0) = 0.9F;
  c.at(0, 1) = 0.8F;
  c.at(1, 1) = 0.4F;
  SoftMutualNearestNeighbour(c);
  EXPECT_FLOAT_EQ(c.at(0, 0), 0.9F);                        // best both ways: unchanged
  EXPECT_FLOAT_EQ(c.at(0, 1), 0.8F * (0.8F / 0.9F) * 1.0F);  // best for b1, not for a0
  EXPECT_FLOAT_EQ(c.at(1, 1), 0.4F * 1.0F * (0.4F / 0.8F));  // best for a1, not for b1
}

TEST(NeighbourhoodConsensus, SupportsAConsistentShiftOverAnIsolatedSpike) {
  // A 5 x 5 grid: every A cell matches the B cell shifted by one column with 0.5, and one
  // stray pair (centre to a far corner) has 0.9 but no neighbour agrees with it.
  Correlation4D c = Grid(5, 5);
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x + 1 < 5; ++x) c.at(y * 5 + x, y * 5 + x + 1) = 0.5F;
  }
  c.at(12, 0) = 0.9F;
  const Correlation4D f = NeighbourhoodConsensus(c, 1, 0.25F);
  // The centre's consistent match gathers its 8 agreeing neighbours (and the spike's weight
  // only where offsets differ by one cell: none here).
  EXPECT_FLOAT_EQ(f.at(12, 13), 9 * 0.5F);
  EXPECT_FLOAT_EQ(f.at(12, 0), 0.9F);
  EXPECT_GT(f.at(12, 13), f.at(12, 0));
}

TEST(NeighbourhoodConsensus, IsSymmetricInTheTwoImages) {
  Correlation4D c = Grid(4, 3);
  cv::RNG rng(11);
  for (float& v : c.values) v = rng.uniform(0.0F, 1.0F);
  Correlation4D transposed = c;
  for (int a = 0; a < c.ACells(); ++a) {
    for (int b = 0; b < c.BCells(); ++b) transposed.at(b, a) = c.at(a, b);
  }
  const Correlation4D f = NeighbourhoodConsensus(c, 1, 0.25F);
  const Correlation4D g = NeighbourhoodConsensus(transposed, 1, 0.25F);
  for (int a = 0; a < c.ACells(); ++a) {
    for (int b = 0; b < c.BCells(); ++b) EXPECT_NEAR(f.at(a, b), g.at(b, a), 1e-5);
  }
}

TEST(ExtractMatchesBothWays, ListsEachDirectionsBestOnce) {
  Correlation4D c = Grid(1, 2);
  c.at(0, 0) = 0.9F;  // mutual
  c.at(1, 0) = 0.5F;  // a1's best is b0, but b0's best is a0
  c.at(0, 1) = 0.3F;  // b1's best is a0, a0's best is b0
  const std::vector<CellMatch> m = ExtractMatchesBothWays(c);
  ASSERT_EQ(m.size(), 3U);
  EXPECT_EQ(m[0].a, 0);
  EXPECT_EQ(m[0].b, 0);
  EXPECT_FLOAT_EQ(m[0].score, 0.9F);
  EXPECT_EQ(m[1].a, 1);
  EXPECT_EQ(m[1].b, 0);
  EXPECT_EQ(m[2].a, 0);
  EXPECT_EQ(m[2].b, 1);
  EXPECT_FLOAT_EQ(m[2].score, 0.3F);
}

}  // namespace
}  // namespace svr::synthesis
