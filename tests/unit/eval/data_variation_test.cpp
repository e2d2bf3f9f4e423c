// Seeded variation for data collection (svr/eval/data_variation.h): scenarios jittered within
// their ranges and still loadable by the harness, appearance overrides the perturbation
// loader accepts, and the twin-pose error's statistics and determinism.

#include "svr/eval/data_variation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "svr/eval/closed_loop.h"
#include "svr/scenario/scenario.h"
#include "svr/world/world_loader.h"

namespace svr::eval {
namespace {

using ::testing::HasSubstr;

std::string Shipped(const std::string& name) { return std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name; }

scenario::Scenario LoadShipped(const std::string& name, world::World& twin) {
  twin = world::LoadWorld(scenario::ScenarioWorldPaths(Shipped(name)).first);
  return scenario::LoadScenario(Shipped(name), twin);
}

TEST(VaryScenario, JittersSpeedsTriggersAndStartsWithinTheirRangesDeterministically) {
  world::World twin;
  const scenario::Scenario original = LoadShipped("cut_in.yaml", twin);
  ASSERT_FALSE(original.agents.empty());
  ASSERT_FALSE(original.agents[0].events.empty());
  ScenarioVariation variation;
  scenario::Scenario a = original, b = original, c = original;
  VaryScenario(a, variation, 7);
  VaryScenario(b, variation, 7);
  VaryScenario(c, variation, 8);
  EXPECT_EQ(a.ego.target_speed_mps, b.ego.target_speed_mps);
  EXPECT_EQ(a.agents[0].speed_mps, b.agents[0].speed_mps);
  EXPECT_NE(a.ego.target_speed_mps, c.ego.target_speed_mps) << "another seed, another episode";

  EXPECT_NEAR(a.ego.target_speed_mps, original.ego.target_speed_mps, variation.target_speed_jitter * original.ego.target_speed_mps);
  EXPECT_GE(a.ego.start.s_m, original.ego.start.s_m);
  EXPECT_LE(a.ego.start.s_m, original.ego.start.s_m + variation.ego_start_max_m);
  for (std::size_t i = 0; i < original.agents.size(); ++i) {
    const auto& before = original.agents[i];
    const auto& after = a.agents[i];
    EXPECT_NEAR(after.speed_mps, before.speed_mps, variation.speed_jitter * before.speed_mps + 1e-12);
    ASSERT_EQ(after.events.size(), before.events.size());
    for (std::size_t e = 0; e < before.events.size(); ++e) {
      EXPECT_EQ(after.events[e].when.kind, before.events[e].when.kind);
      EXPECT_NEAR(after.events[e].when.value, before.events[e].when.value,
                  variation.trigger_jitter * std::abs(before.events[e].when.value) + 1e-12);
    }
  }
}

TEST(VaryScenario, ZeroVariationKeepsTheScenarioAndBadRangesAreRefused) {
  world::World twin;
  const scenario::Scenario original = LoadShipped("car_following.yaml", twin);
  scenario::Scenario same = original;
  VaryScenario(same, ScenarioVariation{0, 0, 0, 0, 0}, 3);
  EXPECT_EQ(same.ego.target_speed_mps, original.ego.target_speed_mps);
  EXPECT_EQ(same.ego.start.s_m, original.ego.start.s_m);
  EXPECT_EQ(same.agents[0].speed_mps, original.agents[0].speed_mps);

  ScenarioVariation bad;
  bad.speed_jitter = 1.5;
  EXPECT_THAT([&] { VaryScenario(same, bad, 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("ScenarioVariation.speed_jitter must be in [0, 0.9] (got 1.5)")));
  bad = {};
  bad.ego_start_max_m = std::nan("");
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(VaryAppearance, OverridesEveryBackgroundMaterialAndTheLightAndTheHarnessAppliesIt) {
  world::World twin;
  LoadShipped("turns.yaml", twin);
  world::Perturbation perturbation;
  VaryAppearance(perturbation, twin, {}, 5);
  int background = 0;
  for (const auto& [name, material] : twin.materials) background += name.rfind("agent_", 0) != 0;
  EXPECT_EQ(static_cast<int>(perturbation.material_overrides.size()), background);
  for (const world::MaterialOverride& o : perturbation.material_overrides) {
    EXPECT_NE(o.name.rfind("agent_", 0), 0u) << o.name;
    ASSERT_TRUE(o.base_color.has_value());
    EXPECT_GE(o.base_color->minCoeff(), 0.0F);
    EXPECT_LE(o.base_color->maxCoeff(), 1.0F);
  }
  ASSERT_TRUE(perturbation.lighting.sun_elevation_deg && perturbation.lighting.ambient);
  EXPECT_GE(*perturbation.lighting.sun_elevation_deg, 20);
  EXPECT_LE(*perturbation.lighting.sun_elevation_deg, 80);

  // The loader accepts it, and the physical world of a loop built with it has the new look.
  LoopConfig config;
  config.scenario_path = Shipped("turns.yaml");
  config.sim = LoopConfig::TruthOnly();
  config.edit_physical = [&](world::Perturbation& p) { VaryAppearance(p, twin, {}, 5); };
  ClosedLoop varied(config);
  config.edit_physical = nullptr;
  ClosedLoop plain(config);
  const std::string road = perturbation.material_overrides.front().name;
  EXPECT_FALSE(varied.physical().materials.at(road).base_color.isApprox(plain.physical().materials.at(road).base_color));
  EXPECT_EQ(varied.twin().materials.at(road).base_color, plain.twin().materials.at(road).base_color) << "the twin stays";
  EXPECT_NE(varied.physical().lighting.sun_elevation_deg, plain.physical().lighting.sun_elevation_deg);
}

TEST(TwinPoseError, IsStationaryWithTheConfiguredSpreadAndOnePosePerStamp) {
  TwinPoseErrorConfig config;
  config.position_std_m = 0.05;
  config.yaw_std_deg = 2.0;
  config.correlation_s = 1.0;
  TwinPoseError error(config, 11);
  const Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  double sum_x2 = 0, sum_yaw2 = 0, lag_product = 0, previous_x = 0;
  constexpr int kSteps = 40000;  // dt 0.1 s: ~2000 correlation times, a std to a few percent
  for (int k = 0; k < kSteps; ++k) {
    const Nanoseconds stamp = static_cast<Nanoseconds>(k) * 100'000'000;
    const Eigen::Isometry3d X = error.Apply(stamp, truth);
    EXPECT_TRUE(X.isApprox(error.Apply(stamp, truth))) << "the same stamp, the same pose";
    const double x = X.translation().x();
    const double yaw = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
    sum_x2 += x * x;
    sum_yaw2 += yaw * yaw;
    if (k > 0) lag_product += x * previous_x;
    previous_x = x;
  }
  const double std_x = std::sqrt(sum_x2 / kSteps);
  const double std_yaw_deg = std::sqrt(sum_yaw2 / kSteps) * 180 / M_PI;
  EXPECT_NEAR(std_x, 0.05, 0.05 * 0.1);
  EXPECT_NEAR(std_yaw_deg, 2.0, 2.0 * 0.1);
  // Lag-one autocorrelation of an OU process sampled every dt: exp(-dt / tau) = 0.905.
  EXPECT_NEAR(lag_product / sum_x2, std::exp(-0.1), 0.03);

  EXPECT_THAT([&] { error.Apply(0, truth); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("is before the previous")));
}

TEST(TwinPoseError, ZeroSpreadIsTheTruthAndBadConfigsAreRefused) {
  TwinPoseError none({0, 0, 2.0}, 1);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(1, 2, 0);
  EXPECT_TRUE(none.Apply(5, truth).isApprox(truth));
  EXPECT_TRUE(none.Apply(5'000'000'000, truth).isApprox(truth));
  EXPECT_THROW(TwinPoseError({0.1, 1, 0}, 1), std::invalid_argument);
  EXPECT_THROW(TwinPoseError({-0.1, 1, 1}, 1), std::invalid_argument);
  EXPECT_THROW(TwinPoseError({0.1, std::nan(""), 1}, 1), std::invalid_argument);
}

}  // namespace
}  // namespace svr::eval
