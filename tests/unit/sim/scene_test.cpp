#include "svr/sim/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_test_worlds.h"

namespace svr::sim {
namespace {

using testing::GroundWorld;
using testing::InvalidArgumentOf;
using ::testing::HasSubstr;
using testing::kGroundId;
using testing::MakeBox;

// Embree intersects in float32: a distance of order 10 m carries ~1e-6 m of rounding (2^-24
// relative, plus the vertex coordinates' own rounding); 1e-5 m leaves a tenfold margin.
constexpr double kFloatDistanceTolerance = 1e-5;

Eigen::Isometry3d Pose(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(Scene, RayAtABoxFaceReturnsTheClosedFormDistanceNormalAndInstance) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", 7, 4, 5, -3, 3, 1));
  const Scene scene(w);

  // From (0, 0, 0.5) along +x the face x = 4 is 4 m away, its normal -x faces the ray.
  const auto hit = scene.Intersect({0, 0, 0.5}, {1, 0, 0}, 100);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->distance, 4.0, kFloatDistanceTolerance);
  EXPECT_TRUE(hit->point.isApprox(Eigen::Vector3d(4, 0, 0.5), kFloatDistanceTolerance));
  EXPECT_TRUE(hit->normal.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-6));
  EXPECT_EQ(hit->instance, 7);
  ASSERT_NE(hit->material, nullptr);
  EXPECT_EQ(hit->material->name, "building");

  // At 30° off the face's normal the distance is 4 / cos 30° (meeting it at y = 2.31).
  const double a = M_PI / 6;
  const auto oblique = scene.Intersect({0, 0, 0.5}, {std::cos(a), std::sin(a), 0}, 100);
  ASSERT_TRUE(oblique.has_value());
  EXPECT_NEAR(oblique->distance, 4.0 / std::cos(a), kFloatDistanceTolerance);

  // Straight down: the ground, 0.5 m below.
  const auto down = scene.Intersect({0, 0, 0.5}, {0, 0, -2}, 100);
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(down->distance, 0.5, kFloatDistanceTolerance);
  EXPECT_EQ(down->instance, kGroundId);
}

TEST(Scene, MaxRangeShorterThanTheSurfaceMisses) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", 7, 4, 5, -0.5, 0.5, 1));
  const Scene scene(w);
  EXPECT_FALSE(scene.Intersect({0, 0, 0.5}, {1, 0, 0}, 3.9).has_value());
  EXPECT_FALSE(scene.Intersect({0, 0, 0.5}, {0, 0, 1}, 100).has_value());  // the sky
  EXPECT_TRUE(scene.Occluded({0, 0, 0.5}, {1, 0, 0}, 4.1));
  EXPECT_FALSE(scene.Occluded({0, 0, 0.5}, {1, 0, 0}, 3.9));
}

TEST(Scene, BatchQueriesAgreeWithSingleRayQueries) {
  world::World w = GroundWorld();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> place(-10, 10);
  for (int i = 0; i < 50; ++i) {
    const double x = place(rng);
    const double y = place(rng);
    w.boxes.push_back(MakeBox("b" + std::to_string(i), static_cast<world::InstanceId>(10 + i), x,
                              x + 0.5, y, y + 0.7, 0.8));
  }
  const Scene scene(w);
  std::vector<Ray> rays(1000);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (auto& ray : rays) {
    const double az = angle(rng);
    const double el = 0.3 * angle(rng) / M_PI;
    ray.origin = Eigen::Vector3f(0, 0, 0.4F);
    ray.direction =
        Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))
            .cast<float>();
    ray.t_far = 30;
  }
  std::vector<RayHit> hits(rays.size());
  scene.IntersectBatch(rays.data(), rays.size(), hits.data());
  std::vector<std::uint8_t> occluded(rays.size());
  scene.OccludedBatch(rays.data(), rays.size(), occluded.data());
  int hit_count = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto single = scene.Intersect(rays[i].origin.cast<double>(),
                                        rays[i].direction.cast<double>(), rays[i].t_far);
    ASSERT_EQ(single.has_value(), hits[i].IsHit()) << "ray " << i;
    EXPECT_EQ(occluded[i] != 0, hits[i].IsHit()) << "ray " << i;
    if (!single) continue;
    ++hit_count;
    EXPECT_NEAR(single->distance, hits[i].distance, kFloatDistanceTolerance) << "ray " << i;
    EXPECT_EQ(single->instance, hits[i].instance) << "ray " << i;
  }
  EXPECT_GT(hit_count, 500);  // most rays point down or at a box
}

// A pose gone wild outside (x = 1e30, NaN) makes rays Embree cannot trace; it asserts on
// them (SIGABRT). They miss instead, and the good rays of the same packet still hit.
TEST(Scene, UntraceableRaysMissAndTheirPacketStillHits) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", 7, 4, 5, -3, 3, 1));
  const Scene scene(w);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Ray> rays(40);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Ray& ray = rays[i];
    ray.origin = Eigen::Vector3f(0, 0, 0.5F);
    ray.t_far = 100;
    switch (i % 5) {
      case 0: break;  // hits the crate at 4 m
      case 1: ray.origin.x() = 1e30F; break;
      case 2: ray.origin.y() = nan; break;
      case 3: ray.direction = Eigen::Vector3f(nan, 0, 0); break;
      case 4: ray.t_far = nan; break;
    }
  }
  std::vector<RayHit> hits(rays.size());
  std::vector<std::uint8_t> occluded(rays.size(), 7);
  for (const std::size_t count : {rays.size(), std::size_t{1}, std::size_t{2}}) {  // packets and a lone ray
    for (std::size_t begin = 0; begin + count <= rays.size(); begin += count) {
      scene.IntersectBatch(rays.data() + begin, count, hits.data() + begin);
      scene.OccludedBatch(rays.data() + begin, count, occluded.data() + begin);
    }
    for (std::size_t i = 0; i < rays.size(); ++i) {
      if (i % 5 == 0) {
        ASSERT_TRUE(hits[i].IsHit()) << "ray " << i << ", batches of " << count;
        EXPECT_NEAR(hits[i].distance, 4.0, kFloatDistanceTolerance);
        EXPECT_EQ(occluded[i], 1);
      } else {
        EXPECT_FALSE(hits[i].IsHit()) << "ray " << i << ", batches of " << count;
        EXPECT_EQ(occluded[i], 0) << "ray " << i << ", batches of " << count;
      }
    }
  }
  EXPECT_FALSE(scene.Intersect({1e30, 0, 0.5}, {1, 0, 0}, 100).has_value());
  EXPECT_FALSE(scene.Occluded({std::nan(""), 0, 0.5}, {1, 0, 0}, 100));
}

TEST(Scene, AgentIsInvisibleUntilPosedAndSeenAtEachNewPose) {
  const Scene static_scene(GroundWorld());
  Scene scene(GroundWorld());
  const world::Material car = testing::MakeMaterial("car", 0.8F, 0.9);
  const AgentHandle agent = scene.AddAgent({0.4, 0.2, 0.15}, car, 42);
  EXPECT_EQ(scene.AgentCount(), 1U);
  // Not posed yet: the ray down at the origin sees the ground.
  EXPECT_EQ(scene.Intersect({0, 0, 1}, {0, 0, -1}, 10)->instance, kGroundId);

  scene.SetAgentPose(agent, Pose(2, 1, 0, M_PI / 2));
  // The box top is at z = 0.15: 0.85 below a ray from z = 1.
  const auto top = scene.Intersect({2, 1, 1}, {0, 0, -1}, 10);
  ASSERT_TRUE(top.has_value());
  EXPECT_EQ(top->instance, 42);
  EXPECT_NEAR(top->distance, 0.85, kFloatDistanceTolerance);
  EXPECT_TRUE(top->normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-6));
  EXPECT_EQ(top->material->name, "car");
  // Turned by 90°: its 0.4 m length runs along y now. A horizontal ray along -y from y = 3
  // meets the face at y = 1 + 0.2, with normal +y in the world.
  const auto side = scene.Intersect({2, 3, 0.1}, {0, -1, 0}, 10);
  ASSERT_TRUE(side.has_value());
  EXPECT_EQ(side->instance, 42);
  EXPECT_NEAR(side->distance, 3 - 1.2, kFloatDistanceTolerance);
  EXPECT_TRUE(side->normal.isApprox(Eigen::Vector3d::UnitY(), 1e-6));

  // Moved: gone from the old place, present at the new one; the static part is unchanged.
  scene.SetAgentPose(agent, Pose(-3, 0, 0));
  EXPECT_EQ(scene.Intersect({2, 1, 1}, {0, 0, -1}, 10)->instance, kGroundId);
  EXPECT_EQ(scene.Intersect({-3, 0, 1}, {0, 0, -1}, 10)->instance, 42);
  EXPECT_EQ(scene.StaticTriangleCount(), static_scene.StaticTriangleCount());
  EXPECT_TRUE(scene.AgentPose(agent).isApprox(Pose(-3, 0, 0)));

  scene.SetAgentVisible(agent, false);
  EXPECT_EQ(scene.Intersect({-3, 0, 1}, {0, 0, -1}, 10)->instance, kGroundId);
  scene.SetAgentVisible(agent, true);
  EXPECT_EQ(scene.Intersect({-3, 0, 1}, {0, 0, -1}, 10)->instance, 42);
}

// A LIMO-sized car (0.32 x 0.22 x 0.25 m) in livery @p livery with body material @p body.
world::AgentAppearance Car(const world::Material& body, int livery = 1) {
  world::AgentAppearance car;
  car.kind = world::AgentKind::kVehicle;
  car.size = {0.32, 0.22, 0.25};
  car.body = body;
  car.livery = livery;
  return car;
}

// The car of Car() at the origin, heading +x. Its parts (agent_mesh.h proportions): wheel
// radius r = min(0.17 l, 0.24 h, 0.3 w) = min(0.0544, 0.06, 0.066) = 0.0544, wheels at
// x = ±0.3 l = ±0.096 with outer faces at y = ±0.11 and hubs of 0.6 r; the body from 0.45 r =
// 0.0245 to the belt at 0.58 h = 0.145; the cabin above it to 0.25, its glass at mid-height
// z = 0.1975 (side windows between x = -0.120 and 0.010 there); head lamps at y = ±[0.2, 0.4] w
// = ±[0.044, 0.088] between z = 0.145 - 0.4 x 0.1205 = 0.0968 and 0.145 - 0.12 x 0.1205 =
// 0.1305, tail lamps at y = ±[0.24, 0.42] w.
TEST(Scene, RaysHitEachPartOfAVehicleWithItsMaterialAndTheAgentsInstance) {
  Scene scene(GroundWorld());
  const AgentHandle car = scene.AddAgent(Car(testing::MakeMaterial("car", 0.8F, 0.9)), 42);
  scene.SetAgentPose(car, Pose(0, 0, 0));
  const auto part_at = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
    const auto hit = scene.Intersect(origin, direction, 10);
    EXPECT_TRUE(hit.has_value()) << origin.transpose();
    if (!hit) return std::string("(nothing)");
    EXPECT_EQ(hit->instance, 42) << origin.transpose();
    return hit->material->name;
  };
  const Eigen::Vector3d kFromLeft(0, -1, 0);   // travelling -y, from the car's left
  const Eigen::Vector3d kFromFront(-1, 0, 0);  // travelling -x
  EXPECT_EQ(part_at({-0.05, 2, 0.1975}, kFromLeft), "car/window");     // left side window
  EXPECT_EQ(part_at({-0.05, -2, 0.1975}, -kFromLeft), "car/window");   // right side window
  EXPECT_EQ(part_at({2, 0, 0.1975}, kFromFront), "car/window");        // windscreen, over the bonnet
  EXPECT_EQ(part_at({-2, 0, 0.1975}, -kFromFront), "car/window");      // rear window
  EXPECT_EQ(part_at({0.096, 2, 0.25 * 0.0544}, kFromLeft), "car/tyre"); // below the hub, below the body
  EXPECT_EQ(part_at({-0.096, 2, 0.0544}, kFromLeft), "car/rim");       // the hub's centre
  EXPECT_EQ(part_at({2, 0.066, 0.1137}, kFromFront), "car/head_light");
  EXPECT_EQ(part_at({-2, -0.073, 0.1137}, -kFromFront), "car/tail_light");
  EXPECT_EQ(part_at({2, 0, 0.04}, kFromFront), "car/trim");            // front bumper
  EXPECT_EQ(part_at({0, 2, 0.1}, kFromLeft), "car");                   // a door
  EXPECT_EQ(part_at({-0.06, 0, 1}, {0, 0, -1}), "car");                // the roof
  const auto roof = scene.Intersect({-0.06, 0, 1}, {0, 0, -1}, 10);
  EXPECT_NEAR(roof->distance, 1 - 0.25, kFloatDistanceTolerance);
  EXPECT_TRUE(roof->normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-6));
  // Under the body between the wheels (z < 0.0245 at the car's side, y = 0.11): the ground
  // shows through, reached at y = -0.05.
  EXPECT_EQ(scene.Intersect({0, 1, 0.02}, {0, -1.05, -0.02}, 10)->instance, kGroundId);
}

// Pedestrian of 0.08 x 0.08 x 0.22 m (agent_mesh.h proportions): head centre at h - 0.065 h =
// 0.2057 (rays 0.2 of its radius higher, 0.2085, meet face or hair, not the seam between
// them), chest at 0.14 (0.47 h .. 0.82 h), legs 0.045 h .. 0.49 h at y = ±0.0082 with radius
// 0.0086, shoes below 0.0099 reaching 0.0163 forward; arms only from 0.39 h up.
TEST(Scene, RaysHitEachPartOfAPedestrianWithItsMaterialAndTheAgentsInstance) {
  Scene scene(GroundWorld());
  world::AgentAppearance walker;
  walker.kind = world::AgentKind::kPedestrian;
  walker.size = {0.08, 0.08, 0.22};
  walker.body = testing::MakeMaterial("shirt", 0.6F, 0.5);
  const AgentHandle agent = scene.AddAgent(walker, 43);
  scene.SetAgentPose(agent, Pose(1, 1, 0, M_PI / 2));  // facing +y now
  const auto part_at = [&](const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
    const auto hit = scene.Intersect(origin, direction, 10);
    EXPECT_TRUE(hit.has_value()) << origin.transpose();
    if (!hit) return std::string("(nothing)");
    EXPECT_EQ(hit->instance, 43) << origin.transpose();
    return hit->material->name;
  };
  EXPECT_EQ(part_at({1, 2, 0.2085}, {0, -1, 0}), "shirt/skin");  // the face
  EXPECT_EQ(part_at({1, 0, 0.2085}, {0, 1, 0}), "shirt/hair");   // the back of the head
  EXPECT_EQ(part_at({1, 2, 0.14}, {0, -1, 0}), "shirt");         // the chest
  EXPECT_EQ(part_at({2, 1, 0.05}, {-1, 0, 0}), "shirt/trim");    // a leg, from the side
  EXPECT_EQ(part_at({1.007, 2, 0.004}, {0, -1, 0}), "shirt/shoe");  // agent y = -0.007: right foot
}

TEST(Scene, AgentsSharingAShapeKeepTheirOwnLiveriesAndBoxesStayBoxes) {
  Scene scene(GroundWorld());
  const int red = *world::FindLivery(world::AgentKind::kVehicle, "red");
  const int blue = *world::FindLivery(world::AgentKind::kVehicle, "blue");
  const AgentHandle a = scene.AddAgent(Car(testing::MakeMaterial("car_a", 0.8F, 0.9), red), 50);
  const AgentHandle b = scene.AddAgent(Car(testing::MakeMaterial("car_b", 0.3F, 0.9), blue), 51);
  const AgentHandle box = scene.AddAgent(Eigen::Vector3d(0.32, 0.22, 0.25), testing::MakeMaterial("crate", 0.5F, 0.5), 52);
  scene.SetAgentPoses({{a, Pose(0, 0, 0)}, {b, Pose(0, 3, 0)}, {box, Pose(0, -3, 0)}});
  const auto bumper = [&](double y) { return scene.Intersect({2, y, 0.04}, {-1, 0, 0}, 10); };
  EXPECT_EQ(bumper(0)->material->base_color, world::Liveries(world::AgentKind::kVehicle)[red].trim);
  EXPECT_EQ(bumper(3)->material->base_color, world::Liveries(world::AgentKind::kVehicle)[blue].trim);
  EXPECT_EQ(bumper(3)->instance, 51);
  EXPECT_EQ(scene.Intersect({0, 5, 0.1}, {0, -1, 0}, 10)->material->name, "car_b");
  // Where a car has a windscreen the box of the same size is a flat crate face at x = 0.16.
  const auto crate = scene.Intersect({2, -3, 0.1975}, {-1, 0, 0}, 10);
  EXPECT_EQ(crate->material->name, "crate");
  EXPECT_NEAR(crate->distance, 2 - 0.16, kFloatDistanceTolerance);
}

TEST(Scene, AddAgentRejectsAnAppearanceItCannotBuild) {
  Scene scene(GroundWorld());
  world::AgentAppearance car = Car(testing::MakeMaterial("car", 0.8F, 0.9), 99);
  EXPECT_THAT(InvalidArgumentOf([&] { scene.AddAgent(car, 1); }),
              HasSubstr("Scene::AddAgent: AgentPartMaterials: livery 99 of a vehicle is out of range [0, 6]"));
  car.livery = 0;
  car.size.z() = -1;
  EXPECT_THAT(InvalidArgumentOf([&] { scene.AddAgent(car, 1); }),
              HasSubstr("Scene::AddAgent: size must be finite and > 0 in every axis, got (0.32 0.22   -1)"));
  car.size.z() = 0.25;
  car.body.pattern_scale_m = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { scene.AddAgent(car, 1); }),
              HasSubstr("Scene::AddAgent: material 'car': pattern_scale_m must be finite and > 0"));
  EXPECT_EQ(scene.AgentCount(), 0U);
}

TEST(Scene, AgentsOfOneSizeMoveIndependently) {
  Scene scene(GroundWorld());
  const world::Material car = testing::MakeMaterial("car", 0.8F, 0.9);
  const AgentHandle a = scene.AddAgent({0.4, 0.2, 0.15}, car, 50);
  const AgentHandle b = scene.AddAgent({0.4, 0.2, 0.15}, car, 51);
  scene.SetAgentPoses({{a, Pose(1, 0, 0)}, {b, Pose(-1, 0, 0)}});
  EXPECT_EQ(scene.Intersect({1, 0, 1}, {0, 0, -1}, 10)->instance, 50);
  EXPECT_EQ(scene.Intersect({-1, 0, 1}, {0, 0, -1}, 10)->instance, 51);
}

// Moving an agent recommits only the top level over the instances: with 10 000 static boxes,
// whose hierarchy takes tens of milliseconds to build, a pose update must cost a tiny fraction
// of that. The factor 20 is far above timing noise on a loaded machine (measured: ~1000x).
TEST(Scene, SetAgentPoseDoesNotRebuildTheStaticHierarchy) {
  world::World w = GroundWorld();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> place(-24, 24);
  for (int i = 0; i < 10000; ++i) {
    const double x = place(rng);
    const double y = place(rng);
    w.boxes.push_back(MakeBox("b" + std::to_string(i), 3, x, x + 0.1, y, y + 0.1, 0.2));
  }
  const auto t0 = std::chrono::steady_clock::now();
  Scene scene(w);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const AgentHandle agent = scene.AddAgent({0.4, 0.2, 0.15}, testing::MakeMaterial("car", 1, 1), 9);
  std::vector<double> update_s;
  for (int i = 0; i < 21; ++i) {
    const auto t1 = std::chrono::steady_clock::now();
    scene.SetAgentPose(agent, Pose(0.01 * i, 0, 0));
    update_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  }
  std::nth_element(update_s.begin(), update_s.begin() + 10, update_s.end());
  EXPECT_LT(update_s[10] * 20, build_s)
      << "median update " << update_s[10] << " s, build " << build_s << " s";
}

TEST(Scene, RoadSurfaceMarkingsAndIntersectionLieInTheirLayers) {
  world::World w = GroundWorld();
  world::Road road;
  road.id = "main";
  road.centerline = {{-10, 0}, {10, 0}};
  road.lanes = 2;
  road.lane_width_m = 0.5;
  road.marking_width_m = 0.04;
  road.dash_length_m = 0.2;
  road.gap_length_m = 0.2;
  road.instance = 20;
  w.roads.push_back(road);
  world::Intersection cross;
  cross.id = "x";
  cross.center = {5, 0};
  cross.size_m = 2;
  cross.instance = 21;
  w.intersections.push_back(cross);
  const Scene scene(w);

  const auto down = [&](double x, double y) { return scene.Intersect({x, y, 1}, {0, 0, -1}, 10); };
  // Asphalt between the lines, 2 mm above the ground.
  auto h = down(-5, 0.25);
  EXPECT_EQ(h->instance, 20);
  EXPECT_EQ(h->material->name, "asphalt");
  EXPECT_NEAR(h->point.z(), kRoadZ, kFloatDistanceTolerance);
  // The right edge line, painted just inside the edge at y = -0.5: centre y = -0.48.
  h = down(-5, -0.48);
  EXPECT_EQ(h->material->name, "marking");
  EXPECT_NEAR(h->point.z(), kMarkingZ, kFloatDistanceTolerance);
  // The dashed centre line: dash over s in [0, 0.2) (x in [-10, -9.8)), gap after it.
  EXPECT_EQ(down(-9.9, 0)->material->name, "marking");
  EXPECT_EQ(down(-9.7, 0)->material->name, "asphalt");
  // Inside the intersection square no line is painted.
  h = down(5.5, -0.48);
  EXPECT_EQ(h->instance, 21);
  EXPECT_NEAR(h->point.z(), kIntersectionZ, kFloatDistanceTolerance);
  // Off the road: the ground.
  EXPECT_EQ(down(-5, 0.6)->instance, kGroundId);
}

TEST(Scene, StopLineIsPaintedAcrossItsLanesAtItsArcLength) {
  world::World w = GroundWorld();
  world::Road road;
  road.id = "main";
  road.centerline = {{0, 0}, {10, 0}};
  road.lanes = 2;
  road.lane_width_m = 0.5;
  road.marking_width_m = 0;
  road.instance = 20;
  w.roads.push_back(road);
  world::StopLine stop;
  stop.id = "stop";
  stop.road = "main";
  stop.s_m = 3;
  stop.lanes = {0};  // the right lane, y in [-0.5, 0]
  stop.width_m = 0.1;
  stop.instance = 22;
  w.stop_lines.push_back(stop);
  const Scene scene(w);
  const auto down = [&](double x, double y) { return scene.Intersect({x, y, 1}, {0, 0, -1}, 10); };
  EXPECT_EQ(down(3.0, -0.25)->instance, 22);
  EXPECT_EQ(down(3.04, -0.25)->instance, 22);
  EXPECT_EQ(down(3.06, -0.25)->instance, 20);  // beyond half its width
  EXPECT_EQ(down(3.0, 0.25)->instance, 20);    // the left lane is not crossed
}

TEST(Scene, WallIsExtrudedToItsHeightAndThickness) {
  world::World w = GroundWorld();
  world::Wall wall;
  wall.id = "w";
  wall.polyline = {{3, -2}, {3, 2}};
  wall.height_m = 0.3;
  wall.thickness_m = 0.1;
  wall.material = "wall";
  wall.instance = 30;
  w.walls.push_back(wall);
  const Scene scene(w);
  const auto hit = scene.Intersect({0, 0, 0.2}, {1, 0, 0}, 10);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->instance, 30);
  EXPECT_NEAR(hit->distance, 3 - 0.05, kFloatDistanceTolerance);
  EXPECT_FALSE(scene.Intersect({0, 0, 0.31}, {1, 0, 0}, 10).has_value());  // above it
  EXPECT_NEAR(scene.Intersect({3, 0, 1}, {0, 0, -1}, 10)->distance, 0.7, kFloatDistanceTolerance);
}

TEST(Scene, CylinderIsAPrismInscribedInItsRadius) {
  world::World w = GroundWorld();
  world::Cylinder pole;
  pole.id = "pole";
  pole.center = {2, 0};
  pole.radius_m = 0.1;
  pole.height_m = 1;
  pole.instance = 31;
  w.cylinders.push_back(pole);
  SceneOptions options;
  options.cylinder_sides = 16;
  const Scene scene(w, options);
  const auto hit = scene.Intersect({0, 0, 0.5}, {1, 0, 0}, 10);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->instance, 31);
  // Vertices lie on the circle: the surface is between r cos(pi / n) and r from the axis.
  EXPECT_GE(hit->distance, 2 - 0.1 - kFloatDistanceTolerance);
  EXPECT_LE(hit->distance, 2 - 0.1 * std::cos(M_PI / 16) + kFloatDistanceTolerance);
}

TEST(Scene, TrafficLightLampsLightUpWithTheirPhase) {
  world::World w = GroundWorld();
  world::TrafficLight light;
  light.id = "tl";
  light.pose.x = 2;
  light.pose.yaw = M_PI;  // the head faces -x, towards the origin
  light.height_m = 0.5;
  light.phases = {{world::LightState::kRed, 2}, {world::LightState::kGreen, 3}};
  light.instance = 40;
  w.traffic_lights.push_back(light);
  Scene scene(w);
  // The red lamp is the top one, 0.04 m above the lamp height.
  const Eigen::Vector3d eye(0, 0, 0.54);
  scene.SetTime(1.0);  // red phase
  const Hit red = scene.Intersect(eye, {1, 0, 0}, 10).value();
  EXPECT_EQ(red.instance, 40);
  EXPECT_EQ(red.material->name, "lamp_red");
  const float lit_red = red.material->base_color.x();
  scene.SetTime(3.0);  // green phase: the red lamp goes dark (the material changes in place)
  EXPECT_EQ(scene.Intersect(eye, {1, 0, 0}, 10).value().material, red.material);
  EXPECT_LT(red.material->base_color.x(), lit_red);
  EXPECT_EQ(scene.Intersect({0, 0, 0.46}, {1, 0, 0}, 10)->material->name, "lamp_green");
}

TEST(Scene, ObjMeshIsScaledAndPlacedByItsPose) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("svr_scene_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // A unit square in the mesh's y-z plane at x = 0.
  std::ofstream(dir / "panel.obj") << "v 0 -0.5 0\nv 0 0.5 0\nv 0 0.5 1\nv 0 -0.5 1\nf 1 2 3 4\n";
  world::World w = GroundWorld();
  w.source_path = (dir / "world.yaml").string();  // mesh paths are relative to it
  world::Mesh mesh;
  mesh.id = "panel";
  mesh.path = "panel.obj";
  mesh.pose.x = 3;
  mesh.scale = 2;  // 2 m tall now
  mesh.instance = 60;
  w.meshes.push_back(mesh);
  const Scene scene(w);
  std::filesystem::remove_all(dir);
  const auto hit = scene.Intersect({0, 0, 1.9}, {1, 0, 0}, 10);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->instance, 60);
  EXPECT_NEAR(hit->distance, 3, kFloatDistanceTolerance);
  EXPECT_FALSE(scene.Intersect({0, 0, 2.1}, {1, 0, 0}, 10).has_value());
}

TEST(Scene, TexturesAreAttachedToTheirObjectNotToTheWorld) {
  // The same box at two poses: the same point of its face gets the same surface coordinates.
  const auto uv_of_face_centre = [](double x, double yaw) {
    world::World w = GroundWorld();
    world::Box box = MakeBox("crate", 7, -0.5, 0.5, -0.5, 0.5, 1);
    box.pose.x = x;
    box.pose.yaw = yaw;
    w.boxes.push_back(box);
    const Scene scene(w);
    // Ray at the face centre of the box's local -x face.
    const Eigen::Isometry3d X_world_box = Pose(x, 0, 0, yaw);
    const Eigen::Vector3d p = X_world_box * Eigen::Vector3d(-0.5, 0.1, 0.6);
    const Eigen::Vector3d d = X_world_box.linear() * Eigen::Vector3d::UnitX();
    Ray ray;
    ray.origin = (p - d).cast<float>();
    ray.direction = d.cast<float>();
    RayHit hit;
    scene.IntersectBatch(&ray, 1, &hit);
    EXPECT_EQ(hit.instance, 7);
    return hit.texture_uv;
  };
  const Eigen::Vector2f a = uv_of_face_centre(2, 0);
  const Eigen::Vector2f b = uv_of_face_centre(-3, 1.0);
  EXPECT_TRUE(a.isApprox(Eigen::Vector2f(0.1F, 0.6F), 1e-5F)) << a.transpose();
  EXPECT_TRUE(b.isApprox(a, 1e-5F)) << b.transpose();
}

TEST(Scene, UnknownMaterialIsRejectedNamingTheObject) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", 7, 4, 5, -0.5, 0.5, 1, "unobtainium"));
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(w); }),
              HasSubstr("Scene: box 'crate': material 'unobtainium' is not defined"));
}

TEST(Scene, InvalidGeometryIsRejectedNamingObjectAndField) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("flat", 7, 4, 5, -0.5, 0.5, 0));
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(w); }),
              HasSubstr("Scene: box 'flat': size.z must be finite and > 0, got 0"));

  world::World r = GroundWorld();
  world::Road road;
  road.id = "stub";
  road.centerline = {{0, 0}};
  r.roads.push_back(road);
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(r); }), HasSubstr("Scene: road 'stub'"));

  world::World s = GroundWorld();
  world::StopLine stop;
  stop.id = "s";
  stop.road = "nowhere";
  s.stop_lines.push_back(stop);
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(s); }),
              HasSubstr("Scene: stop line 's': road 'nowhere' does not exist"));

  world::World m = GroundWorld();
  m.materials["ground"].pattern_scale_m = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(m); }),
              HasSubstr("Scene: material 'ground': pattern_scale_m must be finite and > 0, got 0"));

  Scene scene(GroundWorld());
  EXPECT_THAT(InvalidArgumentOf([&] {
                scene.AddAgent({0.4, 0, 0.1}, {}, 1);
              }),
              HasSubstr("Scene::AddAgent: box_size must be finite and > 0"));
  EXPECT_THROW(scene.SetAgentPose(3, Pose(0, 0, 0)), std::out_of_range);
  EXPECT_THAT(InvalidArgumentOf([&] {
                scene.Intersect({0, 0, 0}, {0, 0, 0}, 1);
              }),
              HasSubstr("Scene::Intersect: direction must be finite and non-zero"));
}

}  // namespace
}  // namespace svr::sim
