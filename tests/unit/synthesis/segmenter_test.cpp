// The instance-buffer segmenter: exact masks of the listed ids, bad input; the scan for the
// instance ids from a minimum up.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "svr/synthesis/segmenter.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(InstanceBufferSegmenter, MasksExactlyTheListedInstances) {
  cv::Mat instances(4, 5, CV_16UC1, cv::Scalar(3));
  instances.at<std::uint16_t>(1, 1) = 700;
  instances.at<std::uint16_t>(2, 3) = 701;
  instances.at<std::uint16_t>(3, 4) = 0;
  const cv::Mat rgb(4, 5, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat mask = InstanceBufferSegmenter().Segment(rgb, instances, {701, 700});
  EXPECT_EQ(cv::countNonZero(mask), 2);
  EXPECT_EQ(mask.at<std::uint8_t>(1, 1), 255);
  EXPECT_EQ(mask.at<std::uint8_t>(2, 3), 255);
  EXPECT_EQ(cv::countNonZero(InstanceBufferSegmenter().Segment(rgb, instances, {})), 0);
}

TEST(InstanceBufferSegmenter, RejectsBadInput) {
  const cv::Mat rgb(4, 5, CV_8UC3);
  const InstanceBufferSegmenter s;
  EXPECT_THAT([&] { s.Segment(rgb, cv::Mat(), {1}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_instances is empty")));
  EXPECT_THAT([&] { s.Segment(rgb, cv::Mat(4, 5, CV_8UC1), {1}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_instances must be CV_16UC1, got CV_8UC1")));
  EXPECT_THAT([&] { s.Segment(rgb, cv::Mat(5, 5, CV_16UC1), {1}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_instances is 5x5 but virtual_rgb is 5x4")));
  EXPECT_THAT([&] { s.Segment(rgb, cv::Mat(4, 5, CV_16UC1), {0}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("object id 0 is the renderer's 'no instance'")));
}

TEST(InstanceIdsAtLeast, ListsThePresentIdsFromTheMinimumUpAscendingOnce) {
  cv::Mat instances(3, 4, CV_16UC1, cv::Scalar(0));  // 0: the sky
  instances.at<std::uint16_t>(0, 1) = 9;
  instances.at<std::uint16_t>(1, 2) = 2;
  instances.at<std::uint16_t>(2, 3) = 9;
  instances.at<std::uint16_t>(2, 0) = 1;
  instances.at<std::uint16_t>(0, 0) = 65535;
  EXPECT_THAT(InstanceIdsAtLeast(instances, 1), ::testing::ElementsAre(1, 2, 9, 65535));
  EXPECT_THAT(InstanceIdsAtLeast(instances, 3), ::testing::ElementsAre(9, 65535));
  EXPECT_TRUE(InstanceIdsAtLeast(cv::Mat(), 1).empty());
}

TEST(InstanceIdsAtLeast, ReadsAViewOfALargerBuffer) {
  cv::Mat buffer(4, 4, CV_16UC1, cv::Scalar(5));
  buffer(cv::Rect(1, 1, 2, 2)).setTo(6);
  EXPECT_THAT(InstanceIdsAtLeast(buffer(cv::Rect(1, 1, 2, 2)), 1), ::testing::ElementsAre(6));
}

TEST(InstanceIdsAtLeast, RejectsOtherTypesAndTheSkyAsMinimum) {
  EXPECT_THAT([] { InstanceIdsAtLeast(cv::Mat(2, 2, CV_8UC1), 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("instances must be CV_16UC1, got CV_8UC1")));
  EXPECT_THAT([] { InstanceIdsAtLeast(cv::Mat(2, 2, CV_16UC1), 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("min_instance must be >= 1 (0 is the sky), got 0")));
}

}  // namespace
}  // namespace svr::synthesis
