// VirtualFrameJoiner: the parts of one stamp joined in any order, the depth awaited only when
// needed, parts whose partners were lost dropped and counted.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/core.hpp>

#include "svr/synthesis/virtual_frame_joiner.h"

namespace svr::synthesis {
namespace {

cv::Mat Rgb() { return cv::Mat(2, 3, CV_8UC3, cv::Scalar(1, 2, 3)); }
cv::Mat Instances() { return cv::Mat(2, 3, CV_16UC1, cv::Scalar(7)); }
cv::Mat Depth() { return cv::Mat(2, 3, CV_32FC1, cv::Scalar(2.0F)); }

TEST(VirtualFrameJoiner, JoinsImageAndInstancesOfOneStampInEitherOrder) {
  VirtualFrameJoiner image_first(false);
  EXPECT_FALSE(image_first.Add(100, VirtualPart::kRgb, Rgb()).complete);
  EXPECT_TRUE(image_first.Add(100, VirtualPart::kInstances, Instances()).complete);
  VirtualFrameJoiner joiner(false);
  EXPECT_FALSE(joiner.Add(100, VirtualPart::kInstances, Instances()).complete);
  const VirtualFrameJoiner::Joined joined = joiner.Add(100, VirtualPart::kRgb, Rgb());
  ASSERT_TRUE(joined.complete);
  EXPECT_EQ(joined.complete->rgb.type(), CV_8UC3);
  EXPECT_EQ(joined.complete->instances.at<std::uint16_t>(1, 2), 7);
  EXPECT_TRUE(joined.complete->depth.empty());
  EXPECT_EQ(joined.dropped_incomplete, 0U);
  EXPECT_EQ(joiner.incomplete(), 0U);
}

TEST(VirtualFrameJoiner, PartsOfDifferentStampsDoNotJoin) {
  VirtualFrameJoiner joiner(false);
  EXPECT_FALSE(joiner.Add(100, VirtualPart::kRgb, Rgb()).complete);
  EXPECT_FALSE(joiner.Add(101, VirtualPart::kInstances, Instances()).complete);
  EXPECT_EQ(joiner.incomplete(), 2U);
}

TEST(VirtualFrameJoiner, WaitsForTheDepthOnlyWhenItIsNeeded) {
  VirtualFrameJoiner with_depth(true);
  EXPECT_FALSE(with_depth.Add(5, VirtualPart::kRgb, Rgb()).complete);
  EXPECT_FALSE(with_depth.Add(5, VirtualPart::kInstances, Instances()).complete);
  const VirtualFrameJoiner::Joined joined = with_depth.Add(5, VirtualPart::kDepth, Depth());
  ASSERT_TRUE(joined.complete);
  EXPECT_FLOAT_EQ(joined.complete->depth.at<float>(0, 0), 2.0F);
}

TEST(VirtualFrameJoiner, DropsOlderIncompleteStampsWhenANewerOneCompletes) {
  VirtualFrameJoiner joiner(false);
  joiner.Add(10, VirtualPart::kRgb, Rgb());              // its instances were lost
  joiner.Add(20, VirtualPart::kInstances, Instances());  // its image was lost
  joiner.Add(40, VirtualPart::kRgb, Rgb());              // newer than 30: kept
  const VirtualFrameJoiner::Joined joined = joiner.Add(30, VirtualPart::kRgb, Rgb());
  EXPECT_FALSE(joined.complete);
  const VirtualFrameJoiner::Joined completed = joiner.Add(30, VirtualPart::kInstances, Instances());
  ASSERT_TRUE(completed.complete);
  EXPECT_EQ(completed.dropped_incomplete, 2U);  // stamps 10 and 20
  EXPECT_EQ(joiner.incomplete(), 1U);           // stamp 40
}

TEST(VirtualFrameJoiner, KeepsAtMostMaxIncompleteStampsDroppingTheOldest) {
  VirtualFrameJoiner joiner(false, 2);
  EXPECT_EQ(joiner.Add(1, VirtualPart::kRgb, Rgb()).dropped_incomplete, 0U);
  EXPECT_EQ(joiner.Add(2, VirtualPart::kRgb, Rgb()).dropped_incomplete, 0U);
  EXPECT_EQ(joiner.Add(3, VirtualPart::kRgb, Rgb()).dropped_incomplete, 1U);  // stamp 1 goes
  EXPECT_EQ(joiner.incomplete(), 2U);
  // A late part of the dropped stamp 1 is the oldest again: it goes at once.
  const VirtualFrameJoiner::Joined late = joiner.Add(1, VirtualPart::kInstances, Instances());
  EXPECT_FALSE(late.complete);
  EXPECT_EQ(late.dropped_incomplete, 1U);
  const VirtualFrameJoiner::Joined three = joiner.Add(3, VirtualPart::kInstances, Instances());
  EXPECT_TRUE(three.complete);
  EXPECT_EQ(three.dropped_incomplete, 1U);  // stamp 2, older than 3
  EXPECT_EQ(joiner.incomplete(), 0U);
}

TEST(VirtualFrameJoiner, DefaultKeepsFourIncompleteStamps) {
  VirtualFrameJoiner joiner(false);
  std::size_t dropped = 0;
  for (std::int64_t stamp = 0; stamp < 6; ++stamp) {
    dropped += joiner.Add(stamp, VirtualPart::kRgb, Rgb()).dropped_incomplete;
  }
  EXPECT_EQ(joiner.incomplete(), VirtualFrameJoiner::kDefaultMaxIncomplete);
  EXPECT_EQ(dropped, 6U - VirtualFrameJoiner::kDefaultMaxIncomplete);
}

TEST(VirtualFrameJoiner, RefusesToKeepNothing) {
  EXPECT_THAT([] { VirtualFrameJoiner joiner(false, 0); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("max_incomplete must be >= 1, got 0")));
}

TEST(VirtualPartName, NamesEachPartAsTheCountersDo) {
  EXPECT_STREQ(NameOf(VirtualPart::kRgb), "virtual image");
  EXPECT_STREQ(NameOf(VirtualPart::kInstances), "virtual instances");
  EXPECT_STREQ(NameOf(VirtualPart::kDepth), "virtual depth");
}

}  // namespace
}  // namespace svr::synthesis
