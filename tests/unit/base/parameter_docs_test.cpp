#include "svr/base/parameter_docs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace svr {
namespace {

using ::testing::HasSubstr;

// A reader in the style of a service's FromConfig: a mode decides which section is read.
void ReadDemo(const ConfigNode& root) {
  const std::string mode = root.Get<std::string>("mode", "sim");
  static_cast<void>(root.GetInRange("rate_hz", 1.0, 1000.0, 50.0));
  if (auto sim = root.OptionalChild("sim")) static_cast<void>(sim->Get<std::string>("scenario"));
  if (mode == "replay") static_cast<void>(root.Child("replay").Get("bag", ""));
  root.RejectUnknownKeys();
}

const std::vector<ParameterDoc> kDemoDocs = {
    {"mode", "sim | replay"},
    {"rate_hz", "status rate, Hz"},
    {"sim.scenario", "scenario file, relative to this file"},
    {"replay.bag", "bag folder"},
};

// Configuration files in a fresh source tree, removed with the fixture.
class ParameterDocsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("svr_parameter_docs_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    Write("demo.yaml", "mode: sim\nsim: {scenario: cut_in.yaml}\n");
    Write("demo.replay.yaml", "mode: replay\nrate_hz: 20\nreplay: {bag: run}\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }

  ParameterTableSpec Spec(std::vector<ParameterDoc> docs = kDemoDocs) const {
    return {"demo", {{"demo.yaml", ""}, {"demo.replay.yaml", "with mode replay"}}, ReadDemo, std::move(docs)};
  }

  // The what() of the std::runtime_error rendering `spec` throws.
  std::string RenderError(const ParameterTableSpec& spec) const {
    try {
      static_cast<void>(RenderParameterTables(spec, dir_.string()));
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a std::runtime_error";
    return "";
  }

  std::filesystem::path dir_;
};

TEST_F(ParameterDocsTest, RendersTheShippedFileThenTheKeysOnlyAVariantReaches) {
  EXPECT_EQ(RenderParameterTables(Spec(), dir_.string()),
            "Read from `demo.yaml` (— in the shipped value: the file leaves the key out):\n"
            "\n"
            "| key | type | default | range | shipped value | meaning |\n"
            "|---|---|---|---|---|---|\n"
            "| `mode` | string | `sim` |  | `sim` | sim \\| replay |\n"
            "| `rate_hz` | double | `50` | [1, 1000] | — | status rate, Hz |\n"
            "| `sim.scenario` | string | required |  | `cut_in.yaml` | scenario file, relative to this file |\n"
            "\n"
            "Read only with mode replay (from `demo.replay.yaml`):\n"
            "\n"
            "| key | type | default | range | shipped value | meaning |\n"
            "|---|---|---|---|---|---|\n"
            "| `replay.bag` | string | `\"\"` |  | `run` | bag folder |\n");
}

TEST_F(ParameterDocsTest, RowsFollowTheDescriptionsNotTheReads) {
  std::vector<ParameterDoc> docs = kDemoDocs;
  std::swap(docs[0], docs[2]);  // sim.scenario, rate_hz, mode, replay.bag
  const std::string table = RenderParameterTables(Spec(docs), dir_.string());
  EXPECT_LT(table.find("`sim.scenario`"), table.find("`rate_hz`"));
  EXPECT_LT(table.find("`rate_hz`"), table.find("`mode`"));
}

TEST_F(ParameterDocsTest, RefusesAKeyReadWithoutDescription) {
  std::vector<ParameterDoc> docs = kDemoDocs;
  docs.erase(docs.begin() + 1);
  EXPECT_EQ(RenderError(Spec(docs)),
            "svr docs parameters demo: 'rate_hz' is read by the code (from demo.yaml) but has no description");
}

TEST_F(ParameterDocsTest, RefusesADescriptionOfAKeyNoReadProduced) {
  std::vector<ParameterDoc> docs = kDemoDocs;
  docs.push_back({"replay.loop", "start over at the end"});
  EXPECT_EQ(RenderError(Spec(docs)),
            "svr docs parameters demo: the description of 'replay.loop' names a key that no read of demo.yaml, "
            "demo.replay.yaml produced");
}

TEST_F(ParameterDocsTest, RefusesAKeyDescribedTwiceOrEmptily) {
  std::vector<ParameterDoc> twice = kDemoDocs;
  twice.push_back({"mode", "again"});
  EXPECT_THAT(RenderError(Spec(twice)), HasSubstr("'mode' is described twice"));
  std::vector<ParameterDoc> empty = kDemoDocs;
  empty[0].meaning = "";
  EXPECT_THAT(RenderError(Spec(empty)), HasSubstr("the description of 'mode' is empty"));
}

TEST_F(ParameterDocsTest, RefusesAVariantThatReachesNothingNew) {
  Write("demo.replay.yaml", "mode: sim\nsim: {scenario: other.yaml}\n");
  std::vector<ParameterDoc> docs = kDemoDocs;
  docs.pop_back();
  EXPECT_EQ(RenderError(Spec(docs)),
            "svr docs parameters demo: demo.replay.yaml reaches no key that the files before it do not");
}

TEST_F(ParameterDocsTest, ListsOptionalSectionsNoFileHas) {
  Write("demo.yaml", "mode: sim\n");
  std::vector<ParameterDoc> docs = kDemoDocs;
  docs.erase(docs.begin() + 2);
  EXPECT_THAT(RenderParameterTables(Spec(docs), dir_.string()),
              HasSubstr("\nLooked up by the code but in none of these files, so not shown: `sim`.\n"));
}

TEST_F(ParameterDocsTest, PassesOnTheReadersConfigError) {
  Write("demo.yaml", "mode: sim\nsim: {scenario: a.yaml}\nrat_hz: 5\n");
  EXPECT_THROW(static_cast<void>(RenderParameterTables(Spec(), dir_.string())), ConfigError);
}

}  // namespace
}  // namespace svr
