#include "svr/base/config.h"

#include <chrono>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace svr {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr const char* kOrigin = "config/demo.yaml";

ConfigNode Parse(const std::string& yaml) { return ConfigNode::FromString(yaml, kOrigin); }

// The what() of the ConfigError `f` throws; records a failure if it throws none.
template <class F>
std::string ConfigErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

// A file in a fresh directory, removed with the fixture.
class ConfigFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("svr_config_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  std::filesystem::path dir_;
};

// The example from the module's contract: line 4 holds the bad value.
constexpr const char* kDemoYaml =
    "# demo configuration\n"
    "imu:\n"
    "  noise_density: 0.01\n"
    "  rate_hz: fast\n";

TEST(ConfigNode, ReadsEverySupportedType) {
  const ConfigNode root = Parse(
      "flag: true\n"
      "count: -3\n"
      "big: -9223372036854775808\n"
      "port: 4294967295\n"
      "huge: 18446744073709551615\n"
      "gain: 2.5\n"
      "scale: 0.25\n"
      "name: imu0\n"
      "weights: [1, 2.5, -3e2]\n"
      "topics: [a, 'b c']\n"
      "ids:\n"
      "  - 4\n"
      "  - -5\n");
  EXPECT_TRUE(root.Get<bool>("flag"));
  EXPECT_EQ(root.Get<int>("count"), -3);
  EXPECT_EQ(root.Get<std::int64_t>("big"), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(root.Get<std::uint32_t>("port"), std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(root.Get<std::uint64_t>("huge"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(root.Get<double>("gain"), 2.5);
  EXPECT_EQ(root.Get<float>("scale"), 0.25f);
  EXPECT_EQ(root.Get<std::string>("name"), "imu0");
  EXPECT_THAT(root.Get<std::vector<double>>("weights"), ElementsAre(1.0, 2.5, -300.0));
  EXPECT_THAT(root.Get<std::vector<std::string>>("topics"), ElementsAre("a", "b c"));
  EXPECT_THAT(root.Get<std::vector<int>>("ids"), ElementsAre(4, -5));
}

TEST(ConfigNode, IntegerKeyAcceptsAnIntegerWrittenForADouble) {
  const ConfigNode root = Parse("rate_hz: 200\n");
  EXPECT_EQ(root.Get<double>("rate_hz"), 200.0);
}

TEST(ConfigNode, ReadsYamlSpecialFloatsAndHexIntegers) {
  const ConfigNode root = Parse("max: .inf\nmin: -.inf\nbad: .nan\nmask: 0xff\n");
  EXPECT_EQ(root.Get<double>("max"), std::numeric_limits<double>::infinity());
  EXPECT_EQ(root.Get<double>("min"), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(root.Get<double>("bad")));
  EXPECT_EQ(root.Get<std::uint32_t>("mask"), 255u);
}

TEST(ConfigNode, OptionalGetReturnsDefaultOnlyWhenKeyIsAbsent) {
  const ConfigNode root = Parse("rate_hz: 50\n");
  EXPECT_EQ(root.Get("rate_hz", 100.0), 50.0);
  EXPECT_EQ(root.Get("missing_hz", 100.0), 100.0);
  EXPECT_EQ(root.Get("frame_id", "base_link"), "base_link");
}

TEST(ConfigNode, OptionalGetStillRejectsAWrongType) {
  const ConfigNode root = Parse("rate_hz: fast\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get("rate_hz", 100.0)); }),
              HasSubstr("key 'rate_hz' (line 1): expected a number (double), got 'fast'"));
}

TEST(ConfigNode, WrongTypeNamesFileKeyPathLineAndExpectedType) {
  const ConfigNode imu = Parse(kDemoYaml).Child("imu");
  EXPECT_EQ(ConfigErrorOf([&] { static_cast<void>(imu.Get<double>("rate_hz")); }),
            "config/demo.yaml: key 'imu.rate_hz' (line 4): expected a number (double), "
            "got 'fast'");
}

TEST(ConfigNode, MissingRequiredKeyNamesFileKeyPathAndKind) {
  const ConfigNode imu = Parse("imu:\n  noise_density: 0.01\n").Child("imu");
  EXPECT_EQ(ConfigErrorOf([&] { static_cast<void>(imu.Get<double>("rate_hz")); }),
            "config/demo.yaml: missing required key 'imu.rate_hz' (a number)");
}

TEST(ConfigNode, NestedChildrenReportTheFullDottedPath) {
  const ConfigNode root = Parse(
      "sensors:\n"
      "  imu:\n"
      "    filter:\n"
      "      cutoff_hz: low\n");
  const ConfigNode filter = root.Child("sensors").Child("imu").Child("filter");
  EXPECT_EQ(filter.Path(), "sensors.imu.filter");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(filter.Get<double>("cutoff_hz")); }),
              HasSubstr("key 'sensors.imu.filter.cutoff_hz' (line 4)"));
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(filter.Get<int>("order")); }),
              HasSubstr("missing required key 'sensors.imu.filter.order' (an integer)"));
}

TEST(ConfigNode, NonIntegerForIntKeyIsRejected) {
  const ConfigNode root = Parse("threads: 3.5\nqueue: 1e3\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<int>("threads")); }),
              HasSubstr("key 'threads' (line 1): expected an integer (int), got '3.5'"));
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<std::int64_t>("queue")); }),
              HasSubstr("key 'queue' (line 2): expected an integer (int64), got '1e3'"));
}

TEST(ConfigNode, NegativeForUnsignedKeyIsRejected) {
  const ConfigNode root = Parse("depth: -1\n");
  EXPECT_THAT(
      ConfigErrorOf([&] { static_cast<void>(root.Get<std::uint32_t>("depth")); }),
      HasSubstr("key 'depth' (line 1): expected a non-negative integer (uint32), got '-1'"));
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<std::uint64_t>("depth")); }),
              HasSubstr("expected a non-negative integer (uint64), got '-1'"));
}

TEST(ConfigNode, IntegerOutsideTheTypeIsRejectedWithItsLimits) {
  const ConfigNode root = Parse("count: 3000000000\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<int>("count")); }),
              HasSubstr("expected an integer (int) in [-2147483648, 2147483647], "
                        "got '3000000000'"));
}

TEST(ConfigNode, FloatOutsideTheTypeIsRejected) {
  const ConfigNode root = Parse("gain: 1e39\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<float>("gain")); }),
              HasSubstr("expected a number (float), got '1e39' (out of range)"));
}

TEST(ConfigNode, BooleanAcceptsOnlyTrueAndFalse) {
  const ConfigNode root = Parse("a: yes\nb: 1\nc: false\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<bool>("a")); }),
              HasSubstr("key 'a' (line 1): expected a boolean (true or false), got 'yes'"));
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<bool>("b")); }), HasSubstr("got '1'"));
  EXPECT_FALSE(root.Get<bool>("c"));
}

TEST(ConfigNode, QuotedNumberIsAStringNotANumber) {
  const ConfigNode root = Parse("rate_hz: \"100\"\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<double>("rate_hz")); }),
              HasSubstr("expected a number (double), got \"100\" (a quoted string)"));
  EXPECT_EQ(root.Get<std::string>("rate_hz"), "100");
}

TEST(ConfigNode, EmptyValueIsNotAValue) {
  const ConfigNode root = Parse("frame_id:\nrate_hz: ~\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<std::string>("frame_id")); }),
              HasSubstr("key 'frame_id' (line 1): expected a string, got an empty value"));
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get("rate_hz", 1.0)); }),
              HasSubstr("key 'rate_hz' (line 2): expected a number (double), got an empty value"));
}

TEST(ConfigNode, ListElementErrorNamesTheIndexAndItsLine) {
  const ConfigNode root = Parse(
      "noise:\n"
      "  - 0.1\n"
      "  - high\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<std::vector<double>>("noise")); }),
              HasSubstr("key 'noise[1]' (line 3): expected a number (double), got 'high'"));
}

TEST(ConfigNode, ScalarForListIsRejected) {
  const ConfigNode root = Parse("ids: 5\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Get<std::vector<int>>("ids")); }),
              HasSubstr("key 'ids' (line 1): expected a list of integers (int), got '5'"));
}

TEST(ConfigNode, RangeAcceptsBothBounds) {
  const ConfigNode root = Parse("lo: 1\nhi: 1000\n");
  EXPECT_EQ(root.GetInRange<double>("lo", 1, 1000), 1.0);
  EXPECT_EQ(root.GetInRange<int>("hi", 1, 1000), 1000);
}

TEST(ConfigNode, ValueOutsideRangeNamesRangeAndValue) {
  const ConfigNode imu = Parse("imu:\n  noise_density: 0.01\n\n  rate_hz: 0\n").Child("imu");
  EXPECT_EQ(ConfigErrorOf([&] { static_cast<void>(imu.GetInRange<double>("rate_hz", 1, 1000)); }),
            "config/demo.yaml: key 'imu.rate_hz' (line 4): expected a value in [1, 1000], got 0");
}

TEST(ConfigNode, RangeRejectsNan) {
  const ConfigNode root = Parse("gain: .nan\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.GetInRange<double>("gain", 0, 1)); }),
              HasSubstr("expected a value in [0, 1], got nan"));
}

TEST(ConfigNode, RangeWithDefaultChecksOnlyPresentValues) {
  const ConfigNode root = Parse("rate_hz: 2000.5\n");
  EXPECT_EQ(root.GetInRange("absent_hz", 1.0, 1000.0, 100.0), 100.0);
  EXPECT_THAT(
      ConfigErrorOf([&] { static_cast<void>(root.GetInRange("rate_hz", 1.0, 1000.0, 100.0)); }),
      HasSubstr("expected a value in [1, 1000], got 2000.5"));
}

TEST(ConfigNode, RangeMisuseIsAProgrammingError) {
  const ConfigNode root = Parse("rate_hz: 10\n");
  EXPECT_THROW(static_cast<void>(root.GetInRange<int>("rate_hz", 10, 1)), std::invalid_argument);
  try {
    static_cast<void>(root.GetInRange("absent", 1, 10, 0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("default 0 for key 'absent' is outside [1, 10]"));
  }
}

TEST(ConfigNode, UnknownKeyNamesLineKnownKeysAndClosestKey) {
  const ConfigNode root = Parse(
      "imu:\n"
      "  noise_density: 0.01\n"
      "  rat_hz: 200\n");
  const ConfigNode imu = root.Child("imu");
  static_cast<void>(imu.Get("noise_density", 0.0));
  static_cast<void>(imu.Get("rate_hz", 100.0));
  EXPECT_EQ(ConfigErrorOf([&] { root.RejectUnknownKeys(); }),
            "config/demo.yaml: unknown key 'imu.rat_hz' (line 3); known keys here: "
            "noise_density, rate_hz; did you mean 'rate_hz'?");
}

TEST(ConfigNode, UnknownKeyWithoutCloseMatchHasNoSuggestion) {
  const ConfigNode root = Parse("rate_hz: 1\nbanana: 2\n");
  static_cast<void>(root.Get<int>("rate_hz"));
  const std::string message = ConfigErrorOf([&] { root.RejectUnknownKeys(); });
  EXPECT_THAT(message, HasSubstr("unknown key 'banana' (line 2); known keys here: rate_hz"));
  EXPECT_THAT(message, ::testing::Not(HasSubstr("did you mean")));
}

TEST(ConfigNode, AllKeysReadPassesRejectUnknownKeys) {
  const ConfigNode root = Parse(
      "imu:\n"
      "  rate_hz: 200\n"
      "cameras:\n"
      "  - name: left\n"
      "debug: true\n");
  static_cast<void>(root.Child("imu").Get<double>("rate_hz"));
  static_cast<void>(root.ChildList("cameras").at(0).Get<std::string>("name"));
  EXPECT_TRUE(root.Has("debug"));
  EXPECT_NO_THROW(root.RejectUnknownKeys());
}

TEST(ConfigNode, UnknownKeyInsideAListElementIsFound) {
  const ConfigNode root = Parse(
      "cameras:\n"
      "  - name: left\n"
      "  - name: right\n"
      "    exposure: 3\n");
  for (const ConfigNode& camera : root.ChildList("cameras")) {
    static_cast<void>(camera.Get<std::string>("name"));
  }
  EXPECT_THAT(ConfigErrorOf([&] { root.RejectUnknownKeys(); }),
              HasSubstr("unknown key 'cameras[1].exposure' (line 4); known keys here: name"));
}

TEST(ConfigNode, MappingNeverOpenedIsNotEnteredByRejectUnknownKeys) {
  const ConfigNode root = Parse("plugin:\n  anything: 1\n");
  EXPECT_TRUE(root.Has("plugin"));
  EXPECT_NO_THROW(root.RejectUnknownKeys());
}

TEST(ConfigNode, ChildOpenedButNotReadListsNoKnownKeys) {
  const ConfigNode root = Parse("imu:\n  rate_hz: 1\n");
  static_cast<void>(root.Child("imu"));
  EXPECT_THAT(ConfigErrorOf([&] { root.RejectUnknownKeys(); }),
              HasSubstr("unknown key 'imu.rate_hz' (line 2); known keys here: (none)"));
}

TEST(ConfigNode, ChildOfWrongTypeOrMissingIsRejected) {
  const ConfigNode root = Parse("imu: 5\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.Child("imu")); }),
              HasSubstr("config/demo.yaml: key 'imu' (line 1): expected a mapping, got '5'"));
  EXPECT_EQ(ConfigErrorOf([&] { static_cast<void>(root.Child("gnss")); }),
            "config/demo.yaml: missing required key 'gnss' (a mapping)");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.OptionalChild("imu")); }),
              HasSubstr("expected a mapping, got '5'"));
}

TEST(ConfigNode, OptionalChildIsEmptyWhenAbsent) {
  const ConfigNode root = Parse("imu:\n  rate_hz: 1\n");
  EXPECT_FALSE(root.OptionalChild("gnss").has_value());
  ASSERT_TRUE(root.OptionalChild("imu").has_value());
  EXPECT_EQ(root.OptionalChild("imu")->Get<int>("rate_hz"), 1);
}

TEST(ConfigNode, EmptyChildValueIsAnEmptyMapping) {
  const ConfigNode root = Parse("imu:\n  # rate_hz: 200\n");
  const ConfigNode imu = root.Child("imu");
  EXPECT_EQ(imu.Get("rate_hz", 100.0), 100.0);
  EXPECT_TRUE(imu.Keys().empty());
}

TEST(ConfigNode, ChildListElementsCarryIndexedPaths) {
  const ConfigNode root = Parse(
      "cameras:\n"
      "  - name: left\n"
      "  - name: 7\n"
      "    fps: slow\n");
  const std::vector<ConfigNode> cameras = root.ChildList("cameras");
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[1].Path(), "cameras[1]");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(cameras[1].Get<int>("fps")); }),
              HasSubstr("key 'cameras[1].fps' (line 4)"));
}

TEST(ConfigNode, ChildListRejectsNonMappingElements) {
  const ConfigNode root = Parse("cameras:\n  - left\n");
  EXPECT_THAT(ConfigErrorOf([&] { static_cast<void>(root.ChildList("cameras")); }),
              HasSubstr("key 'cameras[0]' (line 2): expected a mapping, got 'left'"));
}

TEST(ConfigNode, KeysListsFileOrder) {
  const ConfigNode root = Parse("b: 1\na: 2\nc: 3\n");
  EXPECT_THAT(root.Keys(), ElementsAre("b", "a", "c"));
}

TEST(ConfigNode, ErrorFormatsCrossFieldChecksLikeOtherErrors) {
  const ConfigNode lidar = Parse("lidar:\n  min_range: 5\n  max_range: 1\n").Child("lidar");
  EXPECT_EQ(std::string(lidar.Error("max_range", "must exceed min_range (5)").what()),
            "config/demo.yaml: key 'lidar.max_range' (line 3): must exceed min_range (5)");
  EXPECT_EQ(std::string(lidar.Error("", "inconsistent").what()),
            "config/demo.yaml: key 'lidar' (line 1): inconsistent");
}

TEST(ConfigNode, DuplicateKeyIsRejectedWithBothLines) {
  EXPECT_EQ(ConfigErrorOf([] { Parse("imu:\n  rate_hz: 1\n  rate_hz: 2\n"); }),
            "config/demo.yaml: duplicate key 'imu.rate_hz' (line 3); first defined on line 2");
}

TEST(ConfigNode, SyntaxErrorNamesFileLineAndColumn) {
  EXPECT_THAT(ConfigErrorOf([] { Parse("imu:\n  rate_hz: [1, 2\n  noise: 3\n"); }),
              HasSubstr("config/demo.yaml: YAML syntax error at line 3, column"));
}

TEST(ConfigNode, TopLevelMustBeAMapping) {
  EXPECT_THAT(ConfigErrorOf([] { Parse("- 1\n- 2\n"); }),
              HasSubstr("config/demo.yaml: expected a mapping at the top level, got a list"));
}

// Nine levels of ten aliases each: 10^9 values once expanded, from 12 lines. Walking them
// spun at 100 % CPU for good; the walk stops at its budget instead.
TEST(ConfigNode, AliasBombIsRejectedQuickly) {
  std::string yaml = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 9; ++level) {
    const std::string previous = "*a" + std::to_string(level - 1);
    yaml += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) yaml += (i ? ", " : "") + previous;
    yaml += "]\n";
  }
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(ConfigErrorOf([&] { Parse(yaml); }),
              HasSubstr("config/demo.yaml: more than 1000000 values with its aliases expanded (nested aliases?)"));
  // Loose on purpose (a loaded machine): the unbounded walk takes hours.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30.0);
  // A few aliases, as the shipped worlds use them, are fine.
  const ConfigNode root = Parse("cycle: &c [1, 2]\nagain: *c\n");
  EXPECT_EQ(root.Get<std::vector<int>>("again"), (std::vector<int>{1, 2}));
}

TEST(ConfigNode, EmptyDocumentIsAnEmptyMapping) {
  const ConfigNode root = Parse("# nothing set\n");
  EXPECT_EQ(root.Get("rate_hz", 5), 5);
  EXPECT_NO_THROW(root.RejectUnknownKeys());
}

TEST_F(ConfigFileTest, LoadFileReadsTheFileAndNamesItInErrors) {
  const std::string path = Write("demo.yaml", kDemoYaml);
  const ConfigNode root = ConfigNode::LoadFile(path);
  EXPECT_EQ(root.Origin(), path);
  EXPECT_EQ(root.Child("imu").Get<double>("noise_density"), 0.01);
  EXPECT_EQ(ConfigErrorOf([&] { static_cast<void>(root.Child("imu").Get<double>("rate_hz")); }),
            path + ": key 'imu.rate_hz' (line 4): expected a number (double), got 'fast'");
}

TEST_F(ConfigFileTest, MissingFileIsNamed) {
  const std::string path = (dir_ / "absent.yaml").string();
  EXPECT_EQ(ConfigErrorOf([&] { ConfigNode::LoadFile(path); }),
            path + ": configuration file does not exist");
}

TEST_F(ConfigFileTest, DirectoryIsNotAConfigurationFile) {
  EXPECT_EQ(ConfigErrorOf([&] { ConfigNode::LoadFile(dir_.string()); }),
            dir_.string() + ": configuration path is not a regular file");
}

TEST_F(ConfigFileTest, UnreadableFileIsNamed) {
  if (::geteuid() == 0) {
    GTEST_SKIP() << "root reads files regardless of permissions";
  }
  const std::string path = Write("secret.yaml", "a: 1\n");
  std::filesystem::permissions(path, std::filesystem::perms::none);
  EXPECT_THAT(ConfigErrorOf([&] { ConfigNode::LoadFile(path); }),
              HasSubstr(path + ": cannot open configuration file: "));
}

TEST_F(ConfigFileTest, SyntaxErrorInFileNamesFileAndLine) {
  const std::string path = Write("bad.yaml", "a: 1\nb: [2\n");
  EXPECT_THAT(ConfigErrorOf([&] { ConfigNode::LoadFile(path); }),
              HasSubstr(path + ": YAML syntax error at line 3"));
}

}  // namespace
}  // namespace svr
