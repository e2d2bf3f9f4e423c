#include "svr/world/world_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "svr/base/config.h"
#include "svr/world/road_geometry.h"

namespace svr::world {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr const char* kOrigin = "worlds/test.yaml";

std::string ShippedWorld(const std::string& name) {
  return std::string(SVR_SOURCE_DIR) + "/deploy/worlds/" + name;
}

World Load(const std::string& yaml) { return LoadWorldFromString(yaml, kOrigin); }

// How far p_W lies outside the square of `intersection`, m: the larger of its coordinates in
// the square's frame minus half the side (negative inside). Never more than the Euclidean
// distance to the square, so `OutsideSquare(...) > r` is a safe clearance test.
double OutsideSquare(const Intersection& intersection, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d d = p_W - intersection.center;
  const double c = std::cos(intersection.yaw);
  const double s = std::sin(intersection.yaw);
  const Eigen::Vector2d p_I(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return p_I.cwiseAbs().maxCoeff() - intersection.size_m / 2;
}

// A stop line belongs to the approach of an intersection when it lies just before the square:
// outside it by at most this much (mocam_city: 0.1 m).
constexpr double kApproachM = 0.25;
// File coordinates have at most 4 decimals; points computed from them agree to far better.
constexpr double kCoordinateTolerance = 1e-9;

// The middle of a stop line's bar, in W.
Eigen::Vector2d StopLineCenter(const World& world, const StopLine& stop_line) {
  const StopLineSegment bar = StopLineGeometry(*world.FindRoad(stop_line.road), stop_line);
  return (bar.left_W + bar.right_W) / 2;
}

// The intersection whose approach `stop_line` is on, or nullptr.
const Intersection* ApproachOf(const World& world, const StopLine& stop_line) {
  const Eigen::Vector2d at = StopLineCenter(world, stop_line);
  for (const Intersection& intersection : world.intersections) {
    const double outside = OutsideSquare(intersection, at);
    if (outside > 0 && outside <= kApproachM) return &intersection;
  }
  return nullptr;
}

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

std::string LoadError(const std::string& yaml) {
  return ConfigErrorOf([&] { (void)Load(yaml); });
}

// A valid world to break one line at a time. Line numbers matter to the tests:
//  1 name   3 roads[0]   4 points   5 lanes   6 lane_width_m
constexpr const char* kRoadHeader =
    "name: test\n"
    "roads:\n"
    "  - id: r1\n";

// --- the shipped worlds ----------------------------------------------------------------

TEST(ShippedWorlds, AgxIndoorIsAClosedTwoLaneLoopInAWalledRoom) {
  const World world = LoadWorld(ShippedWorld("agx_indoor.yaml"));
  EXPECT_EQ(world.name, "agx_indoor");
  ASSERT_EQ(world.roads.size(), 1U);
  const Road& loop = world.roads[0];
  EXPECT_TRUE(loop.closed);
  EXPECT_EQ(loop.lanes, 2);
  EXPECT_DOUBLE_EQ(loop.lane_width_m, 0.45);
  // A rounded rectangle 4.4 m x 2.4 m with corner radius 0.8 m, as a polygon of 15 deg steps:
  // straights 2 * (2.8 + 0.8) m, four quarter arcs of 6 chords 2 r sin(7.5 deg).
  const double chord = 2 * 0.8 * std::sin(7.5 * M_PI / 180);
  EXPECT_NEAR(RoadLength(loop), 7.2 + 24 * chord, 1e-3);  // file coordinates have 4 decimals
  EXPECT_FALSE(world.walls.empty());
  EXPECT_GE(world.boxes.size(), 3U);
  EXPECT_GE(world.cylinders.size(), 2U);
  // Room scale: everything lies within about 6.4 m x 4.4 m.
  for (const Wall& wall : world.walls) {
    for (const Eigen::Vector2d& p : wall.polyline) {
      EXPECT_LE(std::abs(p.x()), 3.2);
      EXPECT_LE(std::abs(p.y()), 2.2);
    }
  }
}

TEST(ShippedWorlds, MocamCityHasTwoSignalisedFourWayIntersections) {
  const World world = LoadWorld(ShippedWorld("mocam_city.yaml"));
  EXPECT_EQ(world.name, "mocam_city");
  EXPECT_GE(world.roads.size(), 3U);
  EXPECT_GE(world.traffic_lights.size(), 4U);
  EXPECT_FALSE(world.boxes.empty());
  EXPECT_FALSE(world.cylinders.empty());
  // A 4-way intersection: four stop lines just before its square, each with a light.
  int four_way = 0;
  for (const Intersection& intersection : world.intersections) {
    int signalised_approaches = 0;
    for (const TrafficLight& light : world.traffic_lights) {
      const StopLine* stop_line = world.FindStopLine(light.stop_line);
      ASSERT_NE(stop_line, nullptr);
      ASSERT_NE(world.FindRoad(stop_line->road), nullptr);
      if (ApproachOf(world, *stop_line) == &intersection) {
        ++signalised_approaches;
      }
    }
    four_way += signalised_approaches == 4 ? 1 : 0;
  }
  EXPECT_EQ(four_way, 2);
}

TEST(ShippedWorlds, MocamAvenueHasTwoLanesEachWayAndRoomForThemAtEveryJunction) {
  const World world = LoadWorld(ShippedWorld("mocam_city.yaml"));
  const Road* avenue = world.FindRoad("main_ew");
  ASSERT_NE(avenue, nullptr);
  EXPECT_EQ(avenue->lanes, 4);
  EXPECT_DOUBLE_EQ(RoadWidth(*avenue), 1.8);  // 4 x 0.45 m
  EXPECT_FALSE(LaneRunsAgainstCenterline(*avenue, 0));  // eastbound
  EXPECT_FALSE(LaneRunsAgainstCenterline(*avenue, 1));
  EXPECT_TRUE(LaneRunsAgainstCenterline(*avenue, 2));   // westbound
  EXPECT_TRUE(LaneRunsAgainstCenterline(*avenue, 3));
  // Where a road runs into a junction (its centreline comes inside the square), the square
  // spans the road's full width there.
  int roads_at_junctions = 0;
  for (const Intersection& intersection : world.intersections) {
    for (const Road& road : world.roads) {
      const LanePath centerline = RoadCenterline(road);
      const double s = centerline.Project(intersection.center).s_m;
      const Eigen::Vector2d on = centerline.PointAt(s);
      if (OutsideSquare(intersection, on) >= 0) continue;
      ++roads_at_junctions;
      const double heading = centerline.HeadingAt(s);
      const Eigen::Vector2d half_width =
          RoadWidth(road) / 2 * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
      EXPECT_LE(OutsideSquare(intersection, on + half_width), kCoordinateTolerance)
          << intersection.id << " is narrower than " << road.id;
      EXPECT_LE(OutsideSquare(intersection, on - half_width), kCoordinateTolerance)
          << intersection.id << " is narrower than " << road.id;
    }
  }
  EXPECT_EQ(roads_at_junctions, 16);  // 8 junctions, 2 roads each
  // Stop lines lie before the squares, never inside one, and cross every lane of their
  // direction (both eastbound lanes of the avenue, say).
  for (const StopLine& stop_line : world.stop_lines) {
    const Road& road = *world.FindRoad(stop_line.road);
    const StopLineSegment bar = StopLineGeometry(road, stop_line);
    for (const Intersection& intersection : world.intersections) {
      for (const Eigen::Vector2d& p : {bar.left_W, bar.right_W}) {
        EXPECT_GT(OutsideSquare(intersection, p), stop_line.width_m / 2)
            << stop_line.id << " reaches into " << intersection.id;
      }
    }
    EXPECT_NE(ApproachOf(world, stop_line), nullptr) << stop_line.id;
    ASSERT_FALSE(stop_line.lanes.empty()) << stop_line.id;
    std::vector<int> same_direction;
    for (int lane = 0; lane < road.lanes; ++lane) {
      if (LaneRunsAgainstCenterline(road, lane) ==
          LaneRunsAgainstCenterline(road, stop_line.lanes.front())) {
        same_direction.push_back(lane);
      }
    }
    std::vector<int> lanes = stop_line.lanes;
    std::sort(lanes.begin(), lanes.end());
    EXPECT_EQ(lanes, same_direction) << stop_line.id;
  }
}

TEST(ShippedWorlds, MocamCrossingDirectionsAreNeverGreenTogether) {
  const World world = LoadWorld(ShippedWorld("mocam_city.yaml"));
  // Lights whose stop lines are on different roads at the approaches of the same
  // intersection control crossing directions.
  const auto approach = [&](const TrafficLight& light) {
    return ApproachOf(world, *world.FindStopLine(light.stop_line));
  };
  int crossing_pairs = 0;
  for (const TrafficLight& a : world.traffic_lights) {
    for (const TrafficLight& b : world.traffic_lights) {
      const std::string& road_a = world.FindStopLine(a.stop_line)->road;
      const std::string& road_b = world.FindStopLine(b.stop_line)->road;
      if (&a >= &b || road_a == road_b || approach(a) == nullptr || approach(a) != approach(b)) {
        continue;
      }
      ++crossing_pairs;
      bool a_green = false;
      bool b_green = false;
      for (double t = 0; t < 32; t += 0.1) {  // two 16 s cycles
        const bool both = a.StateAt(t) == LightState::kGreen && b.StateAt(t) == LightState::kGreen;
        EXPECT_FALSE(both) << a.id << " and " << b.id << " are both green at t = " << t;
        a_green = a_green || a.StateAt(t) == LightState::kGreen;
        b_green = b_green || b.StateAt(t) == LightState::kGreen;
      }
      EXPECT_TRUE(a_green && b_green) << a.id << ", " << b.id << " never turn green";
    }
  }
  EXPECT_EQ(crossing_pairs, 8);  // 2 intersections x 2 x 2 approaches
}

TEST(ShippedWorlds, ObjectsStayOffTheRoadsAndJunctions) {
  struct Probe {
    Eigen::Vector2d p;
    double radius;
    std::string id;
  };
  for (const char* file : {"agx_indoor.yaml", "mocam_city.yaml"}) {
    const World world = LoadWorld(ShippedWorld(file));
    std::vector<Probe> probes;
    for (const Box& box : world.boxes) {
      // The footprint's outline, sampled every 5 cm, and its centre.
      const Eigen::Isometry3d X_W_B = box.pose.ToIsometry();
      probes.push_back({{box.pose.x, box.pose.y}, 0, box.id});
      for (double u = -0.5; u <= 0.5; u += 0.05 / std::max(box.size.x(), box.size.y())) {
        for (const Eigen::Vector2d& q : {Eigen::Vector2d(u, -0.5), Eigen::Vector2d(u, 0.5),
                                         Eigen::Vector2d(-0.5, u), Eigen::Vector2d(0.5, u)}) {
          const Eigen::Vector3d p_W =
              X_W_B * Eigen::Vector3d(q.x() * box.size.x(), q.y() * box.size.y(), 0);
          probes.push_back({p_W.head<2>(), 0, box.id});
        }
      }
    }
    for (const Cylinder& cylinder : world.cylinders) {
      probes.push_back({cylinder.center, cylinder.radius_m, cylinder.id});
    }
    for (const TrafficLight& light : world.traffic_lights) {
      probes.push_back({{light.pose.x, light.pose.y}, 0.05, light.id});
    }
    for (const Road& road : world.roads) {
      const LanePath centerline = RoadCenterline(road);
      const double half_width = RoadWidth(road) / 2;
      for (const Probe& probe : probes) {
        EXPECT_GT(std::abs(centerline.Project(probe.p).lateral_m), half_width + probe.radius)
            << file << ": " << probe.id << " at (" << probe.p.transpose() << ") is on road "
            << road.id;
      }
    }
    for (const Intersection& intersection : world.intersections) {
      for (const Probe& probe : probes) {
        EXPECT_GT(OutsideSquare(intersection, probe.p), probe.radius)
            << file << ": " << probe.id << " at (" << probe.p.transpose() << ") is in "
            << intersection.id;
      }
    }
  }
}

TEST(ShippedWorlds, CurbsAndWallsStayOffTheRoads) {
  for (const char* file : {"agx_indoor.yaml", "mocam_city.yaml"}) {
    const World world = LoadWorld(ShippedWorld(file));
    for (const Road& road : world.roads) {
      const LanePath centerline = RoadCenterline(road);
      const double half_width = RoadWidth(road) / 2;
      for (const Wall& wall : world.walls) {
        // The wall's centre line sampled every 5 cm. Points beyond an open road's ends (a
        // curb across the end of a road that meets another, say) project onto the end.
        const LanePath line(wall.polyline, wall.closed);
        for (double s = 0; s < line.Length(); s += 0.05) {
          const Eigen::Vector2d p = line.PointAt(s);
          const PathProjection on = centerline.Project(p);
          if (!road.closed && (on.s_m <= kCoordinateTolerance ||
                               on.s_m >= centerline.Length() - kCoordinateTolerance)) {
            continue;
          }
          EXPECT_GT(std::abs(on.lateral_m), half_width + wall.thickness_m / 2)
              << file << ": " << wall.id << " at (" << p.transpose() << ") is on road " << road.id;
        }
      }
    }
  }
}

TEST(ShippedWorlds, InstanceIdsAreUniqueAndDense) {
  for (const char* file : {"agx_indoor.yaml", "mocam_city.yaml"}) {
    const World world = LoadWorld(ShippedWorld(file));
    std::set<InstanceId> ids{world.ground_instance};
    std::size_t objects = 1;
    const auto collect = [&](const auto& list) {
      for (const auto& object : list) {
        ids.insert(object.instance);
        ++objects;
      }
    };
    collect(world.roads);
    collect(world.intersections);
    collect(world.stop_lines);
    collect(world.walls);
    collect(world.boxes);
    collect(world.cylinders);
    collect(world.meshes);
    collect(world.traffic_lights);
    EXPECT_EQ(ids.size(), objects) << file;
    EXPECT_EQ(*ids.begin(), 1) << file;
    EXPECT_EQ(*ids.rbegin(), objects) << file;
  }
}

// --- ids, materials, sections -------------------------------------------------------------

TEST(LoadWorld, NumbersTheGroundFirstThenObjectsInFileOrder) {
  const World world = Load(
      "name: order\n"
      "boxes:\n"
      "  - {id: b1, x: 3, y: 3, size: [1, 1, 1]}\n"
      "  - {id: b2, x: 5, y: 3, size: [1, 1, 1]}\n"
      "roads:\n"
      "  - {id: r1, points: [0, 0, 10, 0]}\n"
      "cylinders:\n"
      "  - {id: c1, x: 0, y: 5, radius_m: 0.1, height_m: 1}\n");
  EXPECT_EQ(world.ground_instance, 1);
  EXPECT_EQ(world.boxes[0].instance, 2);
  EXPECT_EQ(world.boxes[1].instance, 3);
  EXPECT_EQ(world.roads[0].instance, 4);
  EXPECT_EQ(world.cylinders[0].instance, 5);
  EXPECT_EQ(world.ObjectIdOf(4), "r1");
  EXPECT_EQ(world.source_path, kOrigin);
}

TEST(LoadWorld, ReadsEveryFieldOfEveryKind) {
  const World world = Load(
      "name: full\n"
      "ground: {material: grass, size_m: 12}\n"
      "lighting: {sun_azimuth_deg: 90, sun_elevation_deg: 30, ambient: 0.2,"
      " sky_color: [0.1, 0.2, 0.3]}\n"
      "roads:\n"
      "  - {id: r, points: [0, 0, 10, 0], closed: false, lanes: 3, lane_width_m: 0.5,\n"
      "     material: asphalt, marking_material: marking, marking_width_m: 0.03,\n"
      "     dashed_center: false, dash_length_m: 0.2, gap_length_m: 0.3}\n"
      "intersections:\n"
      "  - {id: x, x: 5, y: 0, yaw_deg: 90, size_m: 1.5, material: asphalt}\n"
      "stop_lines:\n"
      "  - {id: s, road: r, s_m: 4, lanes: [0, 1], width_m: 0.05, material: marking}\n"
      "walls:\n"
      "  - {id: w, points: [0, 5, 10, 5], height_m: 0.5, thickness_m: 0.1, material: wall}\n"
      "boxes:\n"
      "  - {id: b, x: 2, y: 3, yaw_deg: 45, size: [1, 2, 3], base_z_m: 0.5, material: wood}\n"
      "cylinders:\n"
      "  - {id: c, x: 8, y: 3, radius_m: 0.2, height_m: 1.5, material: pole}\n"
      "traffic_lights:\n"
      "  - {id: t, x: 3.5, y: -1, yaw_deg: 180, height_m: 0.4, stop_line: s, offset_s: 3,\n"
      "     phases: [{state: red, duration_s: 4}, {state: green, duration_s: 6}]}\n");
  EXPECT_EQ(world.ground_material, "grass");
  EXPECT_EQ(world.ground_size_m, 12);
  EXPECT_EQ(world.lighting.sun_azimuth_deg, 90);
  EXPECT_EQ(world.lighting.sun_elevation_deg, 30);
  EXPECT_EQ(world.lighting.ambient, 0.2);
  EXPECT_FLOAT_EQ(world.lighting.sky_color.z(), 0.3F);
  const Road& road = world.roads.at(0);
  EXPECT_EQ(road.lanes, 3);
  EXPECT_EQ(road.lane_width_m, 0.5);
  EXPECT_EQ(road.marking_width_m, 0.03);
  EXPECT_FALSE(road.dashed_center);
  EXPECT_EQ(road.dash_length_m, 0.2);
  EXPECT_EQ(road.gap_length_m, 0.3);
  EXPECT_NEAR(world.intersections.at(0).yaw, M_PI / 2, 1e-15);
  EXPECT_EQ(world.intersections.at(0).size_m, 1.5);
  EXPECT_EQ(world.stop_lines.at(0).lanes, (std::vector<int>{0, 1}));
  EXPECT_EQ(world.stop_lines.at(0).width_m, 0.05);
  EXPECT_EQ(world.walls.at(0).height_m, 0.5);
  EXPECT_EQ(world.walls.at(0).thickness_m, 0.1);
  const Box& box = world.boxes.at(0);
  EXPECT_NEAR(box.pose.yaw, M_PI / 4, 1e-15);
  EXPECT_EQ(box.size, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(box.base_z_m, 0.5);
  EXPECT_EQ(box.material, "wood");
  EXPECT_EQ(world.cylinders.at(0).radius_m, 0.2);
  const TrafficLight& light = world.traffic_lights.at(0);
  EXPECT_EQ(light.height_m, 0.4);
  EXPECT_EQ(light.offset_s, 3);
  ASSERT_EQ(light.phases.size(), 2U);
  EXPECT_EQ(light.phases[1].state, LightState::kGreen);
  EXPECT_EQ(light.phases[1].duration_s, 6);
}

TEST(LoadWorld, FilesMayOverrideAndExtendTheBuiltInMaterials) {
  const World world = Load(
      "name: paint\n"
      "materials:\n"
      "  - {name: asphalt, base_color: [0.2, 0.1, 0.0]}\n"
      "  - {name: chalk, base_color: [1, 1, 1], pattern: stripes, pattern_scale_m: 0.3}\n"
      "  - {name: neon, base_color: [1, 0.2, 0.6], emission: 0.9}\n");
  const Material built_in = DefaultMaterials().at("asphalt");
  const Material& asphalt = world.MaterialNamed("asphalt");
  EXPECT_FLOAT_EQ(asphalt.base_color.x(), 0.2F);
  // Fields the file does not give keep the built-in's values.
  EXPECT_EQ(asphalt.pattern, built_in.pattern);
  EXPECT_EQ(asphalt.reflectivity, built_in.reflectivity);
  const Material& chalk = world.MaterialNamed("chalk");
  EXPECT_EQ(chalk.name, "chalk");
  EXPECT_EQ(chalk.pattern, Pattern::kStripes);
  EXPECT_EQ(chalk.pattern_scale_m, 0.3);
  EXPECT_EQ(chalk.reflectivity, Material{}.reflectivity);  // a new name starts from defaults
  EXPECT_EQ(chalk.emission, 0);
  EXPECT_EQ(world.MaterialNamed("neon").emission, 0.9);
  for (const char* name : {"asphalt", "marking", "ground", "wall", "curb", "building", "pole",
                           "grass", "bark", "foliage", "wood", "metal", "light_housing"}) {
    EXPECT_EQ(world.materials.count(name), 1U) << name;
  }
}

TEST(LoadWorld, ResolvesMeshPathsAgainstTheWorldFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("svr_world_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "bench.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(dir / "world.yaml")
      << "name: meshy\n"
         "meshes:\n"
         "  - {id: bench, path: meshes/bench.obj, x: 1, y: 2, yaw_deg: 90, scale: 2}\n";
  const World world = LoadWorld((dir / "world.yaml").string());
  std::filesystem::remove_all(dir);
  ASSERT_EQ(world.meshes.size(), 1U);
  EXPECT_EQ(world.meshes[0].path, (dir / "meshes" / "bench.obj").string());
  EXPECT_EQ(world.meshes[0].scale, 2);
  EXPECT_EQ(world.meshes[0].instance, 2);
}

TEST(ReadLaneRef, AcceptsAnExistingLane) {
  const World world = Load(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n");
  const ConfigNode node = ConfigNode::FromString("road: r1\nlane: 1\n", "scenario.yaml");
  const LaneRef ref = ReadLaneRef(node, world);
  EXPECT_EQ(ref.road, "r1");
  EXPECT_EQ(ref.lane, 1);
}

TEST(ReadLaneRef, RejectsAMissingRoadAndALaneOutOfRange) {
  const World world = Load(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n");
  EXPECT_EQ(ConfigErrorOf([&] {
              ReadLaneRef(ConfigNode::FromString("road: r9\nlane: 0\n", "scenario.yaml"), world);
            }),
            "scenario.yaml: key 'road' (line 1): no road with id 'r9' in world 'test'; roads: r1");
  EXPECT_EQ(ConfigErrorOf([&] {
              ReadLaneRef(ConfigNode::FromString("road: r1\nlane: 2\n", "scenario.yaml"), world);
            }),
            "scenario.yaml: key 'lane' (line 2): lane 2 is out of range: road 'r1' has lanes 0..1");
}

// --- errors: each names file, key path (with line) and reason -------------------------------

TEST(LoadWorldErrors, MissingFileIsNamed) {
  EXPECT_EQ(ConfigErrorOf([] { (void)LoadWorld("/nonexistent/world.yaml"); }),
            "/nonexistent/world.yaml: configuration file does not exist");
}

TEST(LoadWorldErrors, UnknownKeyIsNamedWithItsPathAndTheLikelyKey) {
  const std::string message = LoadError(std::string(kRoadHeader) +
                                        "    points: [0, 0, 10, 0]\n"
                                        "    lane_widht_m: 0.45\n");
  EXPECT_THAT(message,
              StartsWith("worlds/test.yaml: unknown key 'roads[0].lane_widht_m' (line 5)"));
  EXPECT_THAT(message, HasSubstr("did you mean 'lane_width_m'?"));
}

TEST(LoadWorldErrors, UnknownSectionIsNamed) {
  EXPECT_THAT(LoadError("name: test\nboxs: []\n"),
              AllOf(StartsWith("worlds/test.yaml: unknown key 'boxs' (line 2)"),
                    HasSubstr("did you mean 'boxes'?")));
}

TEST(LoadWorldErrors, MissingRequiredFieldIsNamed) {
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: 0, y: 0}\n"),
            "worlds/test.yaml: missing required key 'boxes[0].size' (a list of numbers)");
  EXPECT_EQ(LoadError("roads: []\n"), "worlds/test.yaml: missing required key 'name' (a string)");
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    lanes: 2\n"),
            "worlds/test.yaml: missing required key 'roads[0].points' (a list of numbers)");
}

TEST(LoadWorldErrors, NegativeLaneWidthIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "    lane_width_m: -0.45\n"),
            "worlds/test.yaml: key 'roads[0].lane_width_m' (line 5): must be > 0, got -0.45");
}

TEST(LoadWorldErrors, ZeroLanesAreRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "    lanes: 0\n"),
            "worlds/test.yaml: key 'roads[0].lanes' (line 5): must be >= 1, got 0");
}

TEST(LoadWorldErrors, ZeroOrNegativeSizesAreRejected) {
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: 0, y: 0, size: [1, 1, 0]}\n"),
            "worlds/test.yaml: key 'boxes[0].size' (line 3): height must be in (0, 1e+06], got 0");
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: 0, y: 0, size: [1, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].size' (line 3): expected [length, width, height] "
            "(3 numbers, m), got 2 values");
  EXPECT_EQ(LoadError("name: test\ncylinders:\n"
                      "  - {id: c1, x: 0, y: 0, radius_m: -0.1, height_m: 1}\n"),
            "worlds/test.yaml: key 'cylinders[0].radius_m' (line 3): must be > 0, got -0.1");
  EXPECT_EQ(LoadError("name: test\nwalls:\n"
                      "  - {id: w1, points: [0, 0, 1, 0], thickness_m: 0}\n"),
            "worlds/test.yaml: key 'walls[0].thickness_m' (line 3): must be > 0, got 0");
  EXPECT_EQ(LoadError("name: test\nintersections:\n  - {id: x1, x: 0, y: 0, size_m: -1}\n"),
            "worlds/test.yaml: key 'intersections[0].size_m' (line 3): must be > 0, got -1");
  EXPECT_EQ(LoadError("name: test\nground: {size_m: 0}\n"),
            "worlds/test.yaml: key 'ground.size_m' (line 2): must be > 0, got 0");
}

TEST(LoadWorldErrors, DuplicateIdsAreRejectedAcrossKinds) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "boxes:\n"
                                                 "  - {id: r1, x: 0, y: 3, size: [1, 1, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].id' (line 6): duplicate object id 'r1', already "
            "used by 'roads[0].id' (ids are unique across all kinds of objects)");
}

TEST(LoadWorldErrors, GroundIsAReservedId) {
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: ground, x: 0, y: 0, size: [1, 1, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].id' (line 3): 'ground' is reserved for the ground "
            "plane");
}

TEST(LoadWorldErrors, StopLineOnAMissingRoadIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "stop_lines:\n"
                                                 "  - {id: s1, road: r2, s_m: 3}\n"),
            "worlds/test.yaml: key 'stop_lines[0].road' (line 6): no road with id 'r2'; roads: r1");
}

TEST(LoadWorldErrors, StopLineLaneOutOfRangeIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "stop_lines:\n"
                                                 "  - {id: s1, road: r1, s_m: 3, lanes: [0, 2]}\n"),
            "worlds/test.yaml: key 'stop_lines[0].lanes' (line 6): lane 2 is out of range: "
            "road 'r1' has lanes 0..1");
}

TEST(LoadWorldErrors, StopLineBeyondTheRoadEndIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "stop_lines:\n"
                                                 "  - {id: s1, road: r1, s_m: 10.5}\n"),
            "worlds/test.yaml: key 'stop_lines[0].s_m' (line 6): is 10.5 m, beyond the end of "
            "road 'r1' (length 10 m)");
}

TEST(LoadWorldErrors, TrafficLightOnAMissingStopLineIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                 "stop_lines:\n"
                                                 "  - {id: s1, road: r1, s_m: 3}\n"
                                                 "traffic_lights:\n"
                                                 "  - id: t1\n"
                                                 "    x: 2.9\n"
                                                 "    y: -0.6\n"
                                                 "    stop_line: s2\n"
                                                 "    phases: [{state: red, duration_s: 3}]\n"),
            "worlds/test.yaml: key 'traffic_lights[0].stop_line' (line 11): no stop line with "
            "id 's2'; stop lines: s1");
}

TEST(LoadWorldErrors, TrafficLightPhasesAreChecked) {
  const std::string header = std::string(kRoadHeader) +
                             "    points: [0, 0, 10, 0]\n"
                             "stop_lines: [{id: s1, road: r1, s_m: 3}]\n"
                             "traffic_lights:\n"
                             "  - {id: t1, x: 2.9, y: -0.6, stop_line: s1,\n";
  EXPECT_EQ(LoadError(header + "     phases: []}\n"),
            "worlds/test.yaml: key 'traffic_lights[0].phases' (line 8): must list at least one "
            "phase");
  EXPECT_EQ(LoadError(header + "     phases: [{state: blue, duration_s: 3}]}\n"),
            "worlds/test.yaml: key 'traffic_lights[0].phases[0].state' (line 8): unknown light "
            "state 'blue'; expected red, yellow or green");
  EXPECT_EQ(LoadError(header + "     phases: [{state: red, duration_s: 0}]}\n"),
            "worlds/test.yaml: key 'traffic_lights[0].phases[0].duration_s' (line 8): must be > "
            "0, got 0");
}

TEST(LoadWorldErrors, UndefinedMaterialIsRejectedWithTheDefinedOnes) {
  EXPECT_THAT(LoadError("name: test\nboxes:\n"
                        "  - {id: b1, x: 0, y: 0, size: [1, 1, 1], material: marble}\n"),
              AllOf(StartsWith("worlds/test.yaml: key 'boxes[0].material' (line 3): material "
                               "'marble' is not defined; defined materials: agent_pedestrian, "
                               "agent_vehicle, asphalt, bark,"),
                    HasSubstr("wood")));
  EXPECT_THAT(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 10, 0]\n"
                                                   "    marking_material: paint\n"),
              StartsWith("worlds/test.yaml: key 'roads[0].marking_material' (line 5): material "
                         "'paint' is not defined"));
  EXPECT_THAT(LoadError("name: test\nground: {material: lava}\n"),
              StartsWith("worlds/test.yaml: key 'ground.material' (line 2): material 'lava' is "
                         "not defined"));
}

TEST(LoadWorldErrors, MaterialsAreChecked) {
  EXPECT_EQ(LoadError("name: test\nmaterials:\n  - {name: red, base_color: [255, 0, 0]}\n"),
            "worlds/test.yaml: key 'materials[0].base_color' (line 3): colour component 0 is "
            "255, outside [0, 1] (colours are linear RGB in [0, 1], not 0..255)");
  EXPECT_EQ(LoadError("name: test\nmaterials:\n  - {name: red, pattern: plaid}\n"),
            "worlds/test.yaml: key 'materials[0].pattern' (line 3): unknown pattern 'plaid'; "
            "expected solid, checker, stripes or noise");
  EXPECT_EQ(LoadError("name: test\nmaterials:\n  - {name: red}\n  - {name: red}\n"),
            "worlds/test.yaml: key 'materials[1].name' (line 4): material 'red' is defined twice "
            "in this file");
  EXPECT_EQ(LoadError("name: test\nmaterials:\n  - {name: red, reflectivity: 1.5}\n"),
            "worlds/test.yaml: key 'materials[0].reflectivity' (line 3): expected a value in "
            "[0, 1], got 1.5");
  EXPECT_EQ(LoadError("name: test\nmaterials:\n  - {name: red, emission: -0.1}\n"),
            "worlds/test.yaml: key 'materials[0].emission' (line 3): expected a value in "
            "[0, 1], got -0.1");
}

TEST(LoadWorldErrors, PolylineWithFewerThanTwoPointsIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): polyline has 1 point; an open "
            "polyline needs at least 2");
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    closed: true\n"
                                                 "    points: [0, 0, 5, 0]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 5): polyline has 2 points; a closed "
            "polyline needs at least 3");
}

TEST(LoadWorldErrors, OddNumberOfCoordinatesIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 5]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): expected x, y pairs [x0, y0, x1, "
            "y1, ...], got an odd number (3) of values");
}

TEST(LoadWorldErrors, DegenerateSegmentIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 5, 0, 5, 0, 9, 0]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): polyline segment 1 (point 1 to "
            "point 2) is 0 m long, shorter than the minimum 0.001 m");
  EXPECT_EQ(LoadError("name: test\nwalls:\n"
                      "  - {id: w1, closed: true, points: [0, 0, 4, 0, 4, 4, 0, 0]}\n"),
            "worlds/test.yaml: key 'walls[0].points' (line 3): polyline segment 3 (point 3 to "
            "point 0) is 0 m long, shorter than the minimum 0.001 m (a closed polyline must not "
            "repeat its first point at the end)");
}

TEST(LoadWorldErrors, HairpinTurnIsRejected) {
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 5, 0, 0, 0.2]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): polyline turns by 178 deg at "
            "point 1, more than the 150 deg a polyline may turn at a vertex");
}

TEST(LoadWorldErrors, CornerTighterThanTheRoadIsRejected) {
  // A 0.6 m square loop: the inner edge, 0.45 m inside, would cross itself.
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    closed: true\n"
                                                 "    points: [0, 0, 0.6, 0, 0.6, 0.6, 0, 0.6]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 5): for a road 0.9 m wide: the offset "
            "by 0.45 m to the left folds back at segment 0 (point 0 to point 1): the corner is "
            "tighter than the offset (use a larger corner radius)");
}

TEST(LoadWorldErrors, MeshFileMustExistAndBeObj) {
  EXPECT_EQ(LoadError("name: test\nmeshes:\n  - {id: m1, path: chair.obj, x: 0, y: 0}\n"),
            "worlds/test.yaml: key 'meshes[0].path' (line 3): mesh file 'worlds/chair.obj' does "
            "not exist");
  EXPECT_EQ(LoadError("name: test\nmeshes:\n  - {id: m1, path: chair.stl, x: 0, y: 0}\n"),
            "worlds/test.yaml: key 'meshes[0].path' (line 3): 'chair.stl' is not an OBJ file "
            "(expected a .obj path)");
}

TEST(LoadWorldErrors, NonFiniteCoordinatesAreRejected) {
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: .inf, y: 0, size: [1, 1, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].x' (line 3): must be a finite number, got inf");
}

// A box or ground at 1e30 ended in an OpenCV assertion when the world was drawn, a road to 1e30
// in a triangulator growing without bound: no number in a world exceeds 1e6 (m, deg, s).
TEST(LoadWorldErrors, HugeNumbersAreRejected) {
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: 1e30, y: 0, size: [1, 1, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].x' (line 3): must be within +-1e+06, got 1e+30");
  EXPECT_EQ(LoadError("name: test\nboxes:\n  - {id: b1, x: 0, y: 0, size: [1, 1e30, 1]}\n"),
            "worlds/test.yaml: key 'boxes[0].size' (line 3): width must be in (0, 1e+06], got 1e+30");
  EXPECT_EQ(LoadError("name: test\nground: {size_m: 1e30}\n"),
            "worlds/test.yaml: key 'ground.size_m' (line 2): must be within +-1e+06, got 1e+30");
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, 1e30, 0]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): must be within +-1e+06, got 1e+30");
  EXPECT_EQ(LoadError(std::string(kRoadHeader) + "    points: [0, 0, .nan, 0]\n"),
            "worlds/test.yaml: key 'roads[0].points' (line 4): must be a finite number, got nan");
}

}  // namespace
}  // namespace svr::world
