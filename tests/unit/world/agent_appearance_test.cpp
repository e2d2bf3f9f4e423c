#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "svr/world/agent_appearance.h"
#include "svr/world/world_loader.h"

namespace svr::world {
namespace {

TEST(Liveries, EachKindHasSeveralWithUniqueNamesAndColoursInRange) {
  for (const AgentKind kind : {AgentKind::kVehicle, AgentKind::kPedestrian}) {
    std::set<std::string> names;
    for (const Livery& livery : Liveries(kind)) {
      EXPECT_TRUE(names.insert(livery.name).second) << livery.name;
      for (const Eigen::Vector3f& color : {livery.body, livery.trim, livery.skin, livery.hair}) {
        EXPECT_TRUE((color.array() >= 0).all() && (color.array() <= 1).all()) << livery.name;
      }
    }
    EXPECT_GE(names.size(), 5U) << ToString(kind);
  }
}

TEST(Liveries, LiveryZeroHasTheColourOfTheKindsBuiltInMaterial) {
  const auto materials = DefaultMaterials();
  EXPECT_EQ(Liveries(AgentKind::kVehicle)[0].body, materials.at("agent_vehicle").base_color);
  EXPECT_EQ(Liveries(AgentKind::kPedestrian)[0].body, materials.at("agent_pedestrian").base_color);
}

TEST(FindLivery, FindsByNameWithinTheKindOnly) {
  EXPECT_EQ(FindLivery(AgentKind::kVehicle, "red"), 0);
  EXPECT_EQ(FindLivery(AgentKind::kVehicle, "taxi"), 5);
  EXPECT_EQ(FindLivery(AgentKind::kPedestrian, "taxi"), std::nullopt);
  EXPECT_EQ(FindLivery(AgentKind::kPedestrian, "hi_vis"), 0);
  EXPECT_THAT(LiveryNames(AgentKind::kVehicle), ::testing::StartsWith("red, white, silver"));
}

TEST(DefaultLivery, IsAFixedHashOfTheIdThatSpreadsIdsOverTheLiveries) {
  // FNV-1a("a") = 0xe40c292c = 3826002220; mod 7 (vehicle liveries) = 5, mod 6 = 4.
  EXPECT_EQ(DefaultLivery(AgentKind::kVehicle, "a"), 5);
  EXPECT_EQ(DefaultLivery(AgentKind::kPedestrian, "a"), 4);
  std::set<int> chosen;
  for (char c = 'a'; c <= 'z'; ++c) chosen.insert(DefaultLivery(AgentKind::kVehicle, std::string(1, c)));
  EXPECT_EQ(chosen.size(), Liveries(AgentKind::kVehicle).size());  // 26 ids reach every livery
}

}  // namespace
}  // namespace svr::world
