// The instance-buffer segmenter: exact masks of the listed ids, bad input.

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

}  // namespace
}  // namespace svr::synthesis
