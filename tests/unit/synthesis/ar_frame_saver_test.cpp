// ArFrameSaver: every N-th frame, both PNGs written in BGR as OpenCV reads them back, the
// folder created, bad requests refused naming them, a failed write reported not thrown.

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "svr/synthesis/ar_frame_saver.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/svr_ar_frame_saver_" + name + "_" + std::to_string(::getpid());
}

TEST(ArFrameSaver, SavesEveryNthFrame) {
  const std::string dir = TempPath("every");
  const ArFrameSaver saver(dir, 3);
  EXPECT_FALSE(saver.Saves(1));
  EXPECT_FALSE(saver.Saves(2));
  EXPECT_TRUE(saver.Saves(3));
  EXPECT_TRUE(saver.Saves(6));
  std::filesystem::remove_all(dir);
}

TEST(ArFrameSaver, CreatesTheFolderAndWritesBothFramesAsRgbPngs) {
  const std::string dir = TempPath("write") + "/nested";
  const ArFrameSaver saver(dir, 1);
  ASSERT_TRUE(std::filesystem::is_directory(dir));
  const cv::Mat real(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));  // R G B
  const cv::Mat ar(4, 5, CV_8UC3, cv::Scalar(200, 0, 0));
  EXPECT_EQ(saver.Save(7, real, ar), std::nullopt);
  const cv::Mat real_png = cv::imread(dir + "/real_000007.png");  // B G R
  const cv::Mat ar_png = cv::imread(dir + "/ar_000007.png");
  ASSERT_FALSE(real_png.empty());
  ASSERT_FALSE(ar_png.empty());
  EXPECT_EQ(real_png.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  EXPECT_EQ(ar_png.at<cv::Vec3b>(3, 4), cv::Vec3b(0, 0, 200));
  std::filesystem::remove_all(TempPath("write"));
}

TEST(ArFrameSaver, RefusesBadRequestsNamingThem) {
  EXPECT_THAT([] { ArFrameSaver saver(TempPath("zero"), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("save_every must be >= 1, got 0")));
  const std::string file = TempPath("file");
  std::ofstream(file) << "x";
  EXPECT_THAT([&] { ArFrameSaver saver(file + "/ar", 5); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("cannot create the folder '" + file + "/ar' for saved AR frames")));
  std::filesystem::remove(file);
}

TEST(ArFrameSaver, ReportsAFrameThatCannotBeWritten) {
  const std::string dir = TempPath("gone");
  const ArFrameSaver saver(dir, 1);
  std::filesystem::remove_all(dir);  // the folder disappears under a running node
  const cv::Mat rgb(2, 2, CV_8UC3, cv::Scalar(1, 2, 3));
  const std::optional<std::string> error = saver.Save(1, rgb, rgb);
  ASSERT_TRUE(error);
  EXPECT_THAT(*error, ::testing::AnyOf(HasSubstr("cannot write " + dir + "/ar_000001.png"), HasSubstr("imwrite")));
}

}  // namespace
}  // namespace svr::synthesis
