#include "svr/bag/bag_filter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "bag_test_util.h"
#include "svr/bag/bag_writer.h"

namespace svr::bag {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using test::CheckPayload;
using test::MakePayload;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kStepNs = 100'000'000;  // 10 messages over 0.9 s

std::string Path(const std::string& name) {
  const std::string path = ::testing::TempDir() + name;
  std::filesystem::remove_all(path);
  return path;
}

/// 10 messages alternating /a (even) and /b (odd), 100 ms apart, /b best effort.
std::string MakeBag(const std::string& name) {
  BagWriterConfig config;
  config.directory = Path(name);
  BagWriter writer(config);
  writer.AddTopic({"/a", "std_msgs/msg/Header", "cdr", ""});
  writer.AddTopic({"/b", "std_msgs/msg/Header", "cdr", "- reliability: 2"});
  for (int i = 0; i < 10; ++i) writer.Write(i % 2 == 0 ? "/a" : "/b", kT0 + i * kStepNs, MakePayload(i, 32));
  writer.Close();
  return config.directory;
}

std::vector<std::uint64_t> Indices(const std::string& bag) {
  BagReader reader(bag);
  std::vector<std::uint64_t> indices;
  while (auto message = reader.ReadNext()) indices.push_back(CheckPayload(message->serialized).value());
  return indices;
}

TEST(FilterBag, KeepsTheTimeRangeByteForByte) {
  FilterOptions options;
  options.start_s = 0.25;  // from message 3 (0.3 s)
  options.end_s = 0.7;     // up to message 6 (0.6 s); 0.7 s is excluded
  const std::string out = Path("filter_range_out");
  const BagInfo info = FilterBag(MakeBag("filter_range"), out, options);
  EXPECT_THAT(Indices(out), ElementsAre(3, 4, 5, 6));
  EXPECT_EQ(info.message_count, 4U);
  EXPECT_TRUE(std::filesystem::exists(out + "/metadata.yaml"));
}

TEST(FilterBag, KeepsOnlyTheChosenTopicsWithTheirTypeAndQos) {
  FilterOptions options;
  options.topics = {"/b"};
  const std::string out = Path("filter_topics_out");
  const BagInfo info = FilterBag(MakeBag("filter_topics"), out, options);
  EXPECT_THAT(Indices(out), ElementsAre(1, 3, 5, 7, 9));
  ASSERT_EQ(info.topics.size(), 1U);
  EXPECT_EQ(info.topics[0].first.name, "/b");
  EXPECT_EQ(info.topics[0].first.type, "std_msgs/msg/Header");
  EXPECT_EQ(info.topics[0].first.offered_qos_profiles, "- reliability: 2");
}

TEST(FilterBag, RejectsAnEmptyRangeAndUnknownTopics) {
  const std::string in = MakeBag("filter_errors");
  FilterOptions empty;
  empty.start_s = 0.5;
  empty.end_s = 0.5;
  EXPECT_THAT([&] { FilterBag(in, Path("filter_errors_out"), empty); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("is not after start")));
  FilterOptions unknown;
  unknown.topics = {"/c"};
  EXPECT_THAT([&] { FilterBag(in, Path("filter_errors_out2"), unknown); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("the bag has no topic /c")));
}

}  // namespace
}  // namespace svr::bag
