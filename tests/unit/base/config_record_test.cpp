// ConfigNode::RecordReads(): the parameters a reader reads, for generated documentation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "svr/base/config.h"

namespace svr {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

ConfigNode Recording(const std::string& yaml) {
  ConfigNode root = ConfigNode::FromString(yaml, "config/demo.yaml");
  root.RecordReads();
  return root;
}

std::vector<std::string> KeysOf(const std::vector<ParameterRead>& reads) {
  std::vector<std::string> keys;
  for (const ParameterRead& read : reads) keys.push_back(read.key);
  return keys;
}

// The one read of `key`; a test failure if there is none.
ParameterRead ReadOf(const ConfigNode& root, const std::string& key) {
  for (const ParameterRead& read : root.Reads()) {
    if (read.key == key) return read;
  }
  ADD_FAILURE() << "no read of " << key;
  return {};
}

TEST(ConfigRecord, NothingIsRecordedWithoutRecordReads) {
  const ConfigNode root = ConfigNode::FromString("rate_hz: 50\nimu: {}\n", "demo");
  static_cast<void>(root.Get("rate_hz", 1.0));
  static_cast<void>(root.Has("imu"));
  static_cast<void>(root.OptionalChild("absent"));
  EXPECT_THAT(root.Reads(), IsEmpty());
  EXPECT_THAT(root.AbsentLookups(), IsEmpty());
}

TEST(ConfigRecord, RecordsTypeRequirednessDefaultRangeAndValue) {
  const ConfigNode root = Recording("rate_hz: 50\nframe: base\n");
  static_cast<void>(root.GetInRange("rate_hz", 1.0, 1000.0, 20.0));
  static_cast<void>(root.Get<std::string>("frame"));
  static_cast<void>(root.Get("threads", 0));

  const ParameterRead rate = ReadOf(root, "rate_hz");
  EXPECT_EQ(rate.type, "double");
  EXPECT_FALSE(rate.required);
  EXPECT_EQ(rate.default_value, "20");
  EXPECT_EQ(rate.range, "[1, 1000]");
  EXPECT_THAT(rate.values, ElementsAre("50"));

  const ParameterRead frame = ReadOf(root, "frame");
  EXPECT_EQ(frame.type, "string");
  EXPECT_TRUE(frame.required);
  EXPECT_EQ(frame.default_value, std::nullopt);
  EXPECT_EQ(frame.range, std::nullopt);
  EXPECT_THAT(frame.values, ElementsAre("base"));

  const ParameterRead threads = ReadOf(root, "threads");
  EXPECT_EQ(threads.type, "int");
  EXPECT_EQ(threads.default_value, "0");
  EXPECT_THAT(threads.values, IsEmpty()) << "the file lacks it: the default applied";
}

TEST(ConfigRecord, NamesEveryTypeAndFormatsValuesReadably) {
  const ConfigNode root = Recording(
      "flag: true\nbig: 0x10\nport: 7\nhuge: 8\nscale: 0.1\nweights: [0.1, 2, -3e2]\n"
      "ids: [4, -5]\ntopics: [a, '']\nempty: ''\n");
  static_cast<void>(root.Get<bool>("flag"));
  static_cast<void>(root.Get<std::int64_t>("big"));
  static_cast<void>(root.Get<std::uint32_t>("port"));
  static_cast<void>(root.Get<std::uint64_t>("huge"));
  static_cast<void>(root.Get<float>("scale"));
  static_cast<void>(root.Get<std::vector<double>>("weights"));
  static_cast<void>(root.Get<std::vector<int>>("ids"));
  static_cast<void>(root.Get<std::vector<std::string>>("topics"));
  static_cast<void>(root.Get<std::string>("empty"));
  static_cast<void>(root.Get("tolerance", 1e-9));
  static_cast<void>(root.Get("gain", 0.1 + 0.2));

  std::vector<std::string> types, values;
  for (const ParameterRead& read : root.Reads()) {
    types.push_back(read.type);
    values.push_back(read.values.empty() ? "(default " + *read.default_value + ")" : read.values.front());
  }
  EXPECT_THAT(types, ElementsAre("bool", "int64", "uint32", "uint64", "float", "list of double", "list of int",
                                 "list of string", "string", "double", "double"));
  // Converted values, not the file's spelling (0x10 is 16); doubles and floats as the shortest
  // text that reads back the same (0.1f is "0.1", 0.1 + 0.2 needs 17 digits).
  EXPECT_THAT(values, ElementsAre("true", "16", "7", "8", "0.1", "[0.1, 2, -300]", "[4, -5]", "[a, \"\"]", "\"\"",
                                  "(default 1e-09)", "(default 0.30000000000000004)"));
}

TEST(ConfigRecord, ChildrenShareTheRecordAndListIndicesAreNormalised) {
  const ConfigNode root = Recording(
      "cameras:\n"
      "  - {rate_hz: 15}\n"
      "  - {rate_hz: 30}\n"
      "  - {rate_hz: 15, name: rear}\n"
      "imu: {rate_hz: 200}\n");
  for (const ConfigNode& camera : root.ChildList("cameras")) {
    static_cast<void>(camera.Get("rate_hz", 10.0));
    static_cast<void>(camera.Get("name", "front"));
  }
  static_cast<void>(root.Child("imu").Get<double>("rate_hz"));

  EXPECT_THAT(KeysOf(root.Reads()), ElementsAre("cameras[].rate_hz", "cameras[].name", "imu.rate_hz"))
      << "one parameter per key, in first-read order; sections are not parameters";
  EXPECT_THAT(ReadOf(root, "cameras[].rate_hz").values, ElementsAre("15", "30")) << "distinct values";
  EXPECT_THAT(ReadOf(root, "cameras[].name").values, ElementsAre("rear"));
}

TEST(ConfigRecord, AKeyReadTwiceIsOneParameter) {
  const ConfigNode root = Recording("lidar: {rate_hz: 10}\n");
  static_cast<void>(root.OptionalChild("lidar")->GetInRange("rate_hz", 0.1, 100.0, 20.0));
  static_cast<void>(root.OptionalChild("lidar")->Get("rate_hz", 20.0));
  ASSERT_EQ(root.Reads().size(), 1u);
  EXPECT_EQ(root.Reads()[0].range, "[0.1, 100]");
}

TEST(ConfigRecord, HasAloneIsNoParameterAndARequiredReadAfterItIsOptional) {
  const ConfigNode root = Recording("search: cube27\n");
  if (root.Has("search")) static_cast<void>(root.Get<std::string>("search"));
  if (root.Has("matrix")) static_cast<void>(root.Get<std::vector<double>>("matrix"));

  EXPECT_THAT(KeysOf(root.Reads()), ElementsAre("search"));
  EXPECT_FALSE(ReadOf(root, "search").required) << "the code reads it only where the file has it";
  EXPECT_EQ(ReadOf(root, "search").default_value, std::nullopt);
  EXPECT_THAT(root.AbsentLookups(), ElementsAre("matrix"));
}

TEST(ConfigRecord, AbsentOptionalSectionsAreLookupsNotParameters) {
  const ConfigNode root = Recording("present: {a: 1}\nlist: [{}, {}]\n");
  static_cast<void>(root.OptionalChild("present"));
  static_cast<void>(root.OptionalChild("ego"));
  static_cast<void>(root.OptionalChild("ego"));
  for (const ConfigNode& element : root.ChildList("list")) static_cast<void>(element.OptionalChild("mount"));

  EXPECT_THAT(root.Reads(), IsEmpty());
  EXPECT_THAT(root.AbsentLookups(), ElementsAre("ego", "list[].mount")) << "normalised, deduplicated";
}

TEST(ConfigRecord, RecordingChangesNoValueAndNoError) {
  const std::string yaml = "rate_hz: 5000\nname: x\n";
  const ConfigNode plain = ConfigNode::FromString(yaml, "config/demo.yaml");
  const ConfigNode recording = Recording(yaml);
  for (const ConfigNode* root : {&plain, &recording}) {
    EXPECT_EQ(root->Get("name", "y"), "x");
    try {
      static_cast<void>(root->GetInRange("rate_hz", 1.0, 1000.0, 20.0));
      ADD_FAILURE() << "expected a ConfigError";
    } catch (const ConfigError& e) {
      EXPECT_STREQ(e.what(), "config/demo.yaml: key 'rate_hz' (line 1): expected a value in [1, 1000], got 5000");
    }
    EXPECT_NO_THROW(root->RejectUnknownKeys());
  }
}

TEST(ConfigRecord, ReadsBeforeRecordReadsAreNotRecorded) {
  ConfigNode root = ConfigNode::FromString("a: 1\nb: 2\n", "demo");
  static_cast<void>(root.Get<int>("a"));
  root.RecordReads();
  static_cast<void>(root.Get<int>("b"));
  EXPECT_THAT(KeysOf(root.Reads()), ElementsAre("b"));
}

}  // namespace
}  // namespace svr
