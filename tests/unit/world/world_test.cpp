#include "svr/world/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace svr::world {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// Products of a cos/sin pair with metre-scale coordinates: a few ulp.
constexpr double kRoundingTolerance = 1e-12;

TrafficLight GreenYellowRed(double offset_s) {
  TrafficLight light;
  light.id = "tl";
  light.phases = {{LightState::kGreen, 5}, {LightState::kYellow, 2}, {LightState::kRed, 9}};
  light.offset_s = offset_s;
  return light;
}

TEST(Pose2, ToIsometryPlacesTheObjectFrameInTheWorld) {
  const Pose2 pose{1.0, 2.0, kPi / 2};
  const Eigen::Vector3d p_W = pose.ToIsometry() * Eigen::Vector3d(1, 0, 0.5);
  // +x of the object is +y of the world at yaw 90 deg: (1, 2) + (0, 1), z unchanged.
  EXPECT_NEAR(p_W.x(), 1.0, kRoundingTolerance);
  EXPECT_NEAR(p_W.y(), 3.0, kRoundingTolerance);
  EXPECT_NEAR(p_W.z(), 0.5, kRoundingTolerance);
}

TEST(TrafficLight, StateFollowsThePhasesThroughTheCycle) {
  const TrafficLight light = GreenYellowRed(0);
  EXPECT_EQ(light.StateAt(0), LightState::kGreen);
  EXPECT_EQ(light.StateAt(4.99), LightState::kGreen);
  EXPECT_EQ(light.StateAt(5), LightState::kYellow);
  EXPECT_EQ(light.StateAt(6.5), LightState::kYellow);
  EXPECT_EQ(light.StateAt(7), LightState::kRed);
  EXPECT_EQ(light.StateAt(15.9), LightState::kRed);
  EXPECT_EQ(light.StateAt(16), LightState::kGreen);  // cycle of 5 + 2 + 9 = 16 s repeats
  EXPECT_EQ(light.StateAt(16 * 10 + 5.5), LightState::kYellow);
}

TEST(TrafficLight, OffsetStartsTheCycleLater) {
  // offset 8 s: at t = 0 the light is 8 s into its cycle (red), green from t = 8 to 13.
  const TrafficLight light = GreenYellowRed(8);
  EXPECT_EQ(light.StateAt(0), LightState::kRed);
  EXPECT_EQ(light.StateAt(7.9), LightState::kRed);
  EXPECT_EQ(light.StateAt(8), LightState::kGreen);
  EXPECT_EQ(light.StateAt(13), LightState::kYellow);
}

TEST(TrafficLight, NegativeTimesWrapIntoTheCycle) {
  const TrafficLight light = GreenYellowRed(0);
  EXPECT_EQ(light.StateAt(-1), LightState::kRed);      // 15 s into the cycle
  EXPECT_EQ(light.StateAt(-10), LightState::kYellow);  // 6 s into the cycle
}

TEST(TrafficLight, WithoutPhasesIsRed) {
  TrafficLight light;
  EXPECT_EQ(light.StateAt(3), LightState::kRed);
}

World SmallWorld() {
  World world;
  world.name = "small";
  world.materials["asphalt"] = Material{"asphalt"};
  world.ground_instance = 1;
  Road road;
  road.id = "r1";
  road.centerline = {{0, 0}, {1, 0}};
  road.instance = 2;
  world.roads.push_back(road);
  StopLine stop_line;
  stop_line.id = "s1";
  stop_line.road = "r1";
  stop_line.instance = 3;
  world.stop_lines.push_back(stop_line);
  Box box;
  box.id = "b1";
  box.instance = 4;
  world.boxes.push_back(box);
  TrafficLight light;
  light.id = "tl1";
  light.instance = 5;
  world.traffic_lights.push_back(light);
  return world;
}

TEST(World, ObjectIdOfNamesEveryInstanceAndNothingElse) {
  const World world = SmallWorld();
  EXPECT_EQ(world.ObjectIdOf(1), "ground");
  EXPECT_EQ(world.ObjectIdOf(2), "r1");
  EXPECT_EQ(world.ObjectIdOf(3), "s1");
  EXPECT_EQ(world.ObjectIdOf(4), "b1");
  EXPECT_EQ(world.ObjectIdOf(5), "tl1");
  EXPECT_EQ(world.ObjectIdOf(6), "");
  EXPECT_EQ(world.ObjectIdOf(kNoInstance), "");
}

TEST(World, FindsRoadsAndStopLinesById) {
  const World world = SmallWorld();
  ASSERT_NE(world.FindRoad("r1"), nullptr);
  EXPECT_EQ(world.FindRoad("r1")->instance, 2);
  EXPECT_EQ(world.FindRoad("nope"), nullptr);
  ASSERT_NE(world.FindStopLine("s1"), nullptr);
  EXPECT_EQ(world.FindStopLine("r1"), nullptr);  // ids of other kinds are not stop lines
}

TEST(World, MaterialNamedThrowsOutOfRangeNamingTheMaterial) {
  const World world = SmallWorld();
  EXPECT_EQ(world.MaterialNamed("asphalt").name, "asphalt");
  try {
    (void)world.MaterialNamed("marble");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_THAT(e.what(), HasSubstr("world 'small' has no material 'marble'"));
  }
}

TEST(World, TwinDefaultsHaveIdentityOffsetAndCameraEffects) {
  const World world;
  EXPECT_TRUE(world.X_physical_virtual.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(world.camera_effects.noise_sigma, 0);
  EXPECT_EQ(world.camera_effects.blur_sigma_px, 0);
  EXPECT_EQ(world.camera_effects.exposure_gain, 1);
  EXPECT_EQ(world.camera_effects.gamma, 1);
}

}  // namespace
}  // namespace svr::world
