#include "svr/world/perturbation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "svr/base/config.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace svr::world {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// The perturbation bakes p_P = R p_V + t in double; the tests compute the same product with
// Eigen's 3-D isometry. Both round a handful of products of coordinates under 20 m, so they
// agree to a few 1e-15 m; 1e-12 m (a billionth of a millimetre) leaves margin for that and
// nothing else: any real difference is a bug.
constexpr double kBakeTolerance = 1e-12;
// Arc lengths and headings recomputed from baked polylines: sums over dozens of segments.
constexpr double kRecomputedTolerance = 1e-9;

constexpr const char* kPerturbationOrigin = "worlds/test.physical.yaml";

std::string ShippedWorld(const std::string& name) {
  return std::string(SVR_SOURCE_DIR) + "/deploy/worlds/" + name;
}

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

double AngleDifference(double a, double b) { return std::remainder(a - b, 2 * kPi); }

Eigen::Vector2d Map(const Eigen::Isometry3d& X, const Eigen::Vector2d& p) {
  return (X * Eigen::Vector3d(p.x(), p.y(), 0)).head<2>();
}

double Yaw(const Eigen::Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

template <class T>
const T* ById(const std::vector<T>& objects, const std::string& id) {
  const auto it =
      std::find_if(objects.begin(), objects.end(), [&](const T& o) { return o.id == id; });
  return it == objects.end() ? nullptr : &*it;
}

void ExpectPointMapped(const Eigen::Isometry3d& X, const Eigen::Vector2d& p_V,
                       const Eigen::Vector2d& p_P, const std::string& what) {
  EXPECT_NEAR((Map(X, p_V) - p_P).norm(), 0, kBakeTolerance) << what;
}

void ExpectPoseMapped(const Eigen::Isometry3d& X, const Pose2& V, const Pose2& P,
                      const std::string& what) {
  ExpectPointMapped(X, {V.x, V.y}, {P.x, P.y}, what);
  EXPECT_NEAR(AngleDifference(P.yaw, V.yaw + Yaw(X)), 0, kBakeTolerance) << what;
}

// Every object of `twin` that the perturbation neither removes nor perturbs is in
// `physical` with the same instance id, moved by exactly X_physical_virtual.
void ExpectUnperturbedObjectsMovedByTheOffset(const World& twin, const World& physical,
                                              const Perturbation& perturbation) {
  const Eigen::Isometry3d& X = physical.X_physical_virtual;
  std::set<std::string> changed(perturbation.removed_ids.begin(), perturbation.removed_ids.end());
  for (const ObjectError& error : perturbation.object_errors) {
    changed.insert(error.id);
  }
  int compared = 0;
  const auto counterpart = [&](const auto& list, const auto& object) {
    const auto* other = ById(list, object.id);
    if (other != nullptr) {
      EXPECT_EQ(other->instance, object.instance) << object.id;
      ++compared;
    } else {
      ADD_FAILURE() << object.id << " is missing from the physical world";
    }
    return other;
  };
  ExpectPoseMapped(X, twin.ground_pose, physical.ground_pose, "ground");
  for (const Road& road : twin.roads) {
    if (changed.count(road.id) != 0) continue;
    const Road* p = counterpart(physical.roads, road);
    ASSERT_NE(p, nullptr);
    ASSERT_EQ(p->centerline.size(), road.centerline.size());
    for (std::size_t i = 0; i < road.centerline.size(); ++i) {
      ExpectPointMapped(X, road.centerline[i], p->centerline[i], road.id);
    }
  }
  for (const Intersection& intersection : twin.intersections) {
    if (changed.count(intersection.id) != 0) continue;
    const Intersection* p = counterpart(physical.intersections, intersection);
    ASSERT_NE(p, nullptr);
    ExpectPoseMapped(X, {intersection.center.x(), intersection.center.y(), intersection.yaw},
                     {p->center.x(), p->center.y(), p->yaw}, intersection.id);
    EXPECT_EQ(p->size_m, intersection.size_m);
  }
  for (const StopLine& stop_line : twin.stop_lines) {
    const StopLine* p = counterpart(physical.stop_lines, stop_line);
    ASSERT_NE(p, nullptr);
    if (changed.count(stop_line.road) != 0) continue;  // it follows its perturbed road
    const StopLineSegment v = StopLineGeometry(*twin.FindRoad(stop_line.road), stop_line);
    const StopLineSegment q = StopLineGeometry(*physical.FindRoad(p->road), *p);
    EXPECT_NEAR((Map(X, v.right_W) - q.right_W).norm(), 0, kRecomputedTolerance) << p->id;
    EXPECT_NEAR((Map(X, v.left_W) - q.left_W).norm(), 0, kRecomputedTolerance) << p->id;
  }
  for (const Wall& wall : twin.walls) {
    if (changed.count(wall.id) != 0) continue;
    const Wall* p = counterpart(physical.walls, wall);
    ASSERT_NE(p, nullptr);
    for (std::size_t i = 0; i < wall.polyline.size(); ++i) {
      ExpectPointMapped(X, wall.polyline[i], p->polyline[i], wall.id);
    }
    EXPECT_EQ(p->height_m, wall.height_m);
  }
  for (const Box& box : twin.boxes) {
    if (changed.count(box.id) != 0) continue;
    const Box* p = counterpart(physical.boxes, box);
    ASSERT_NE(p, nullptr);
    ExpectPoseMapped(X, box.pose, p->pose, box.id);
    EXPECT_EQ(p->size, box.size);
  }
  for (const Cylinder& cylinder : twin.cylinders) {
    if (changed.count(cylinder.id) != 0) continue;
    const Cylinder* p = counterpart(physical.cylinders, cylinder);
    ASSERT_NE(p, nullptr);
    ExpectPointMapped(X, cylinder.center, p->center, cylinder.id);
    EXPECT_EQ(p->radius_m, cylinder.radius_m);
  }
  for (const Mesh& mesh : twin.meshes) {
    if (changed.count(mesh.id) != 0) continue;
    const Mesh* p = counterpart(physical.meshes, mesh);
    ASSERT_NE(p, nullptr);
    ExpectPoseMapped(X, mesh.pose, p->pose, mesh.id);
  }
  for (const TrafficLight& light : twin.traffic_lights) {
    if (changed.count(light.id) != 0) continue;
    const TrafficLight* p = counterpart(physical.traffic_lights, light);
    ASSERT_NE(p, nullptr);
    ExpectPoseMapped(X, light.pose, p->pose, light.id);
    EXPECT_EQ(p->stop_line, light.stop_line);
  }
  EXPECT_GT(compared, 5);
}

// --- the shipped physical worlds ---------------------------------------------------------

struct Shipped {
  const char* world;
  const char* perturbation;
};
constexpr Shipped kShipped[] = {{"agx_indoor.yaml", "agx_indoor.physical.yaml"},
                                {"mocam_city.yaml", "mocam_city.physical.yaml"}};

TEST(ShippedPhysicalWorlds, AreOffsetByThirtyCentimetresAndTwoDegrees) {
  for (const Shipped& files : kShipped) {
    const World physical =
        LoadPhysicalWorld(ShippedWorld(files.world), ShippedWorld(files.perturbation));
    const Eigen::Isometry3d& X = physical.X_physical_virtual;
    EXPECT_NEAR(X.translation().head<2>().norm(), 0.3, 1e-12) << files.world;
    EXPECT_NEAR(std::abs(Yaw(X)), 2 * kDeg, 1e-12) << files.world;
    EXPECT_EQ(X.translation().z(), 0);
  }
}

TEST(ShippedPhysicalWorlds, DifferFromTheTwinByExactlyTheOffset) {
  for (const Shipped& files : kShipped) {
    const World twin = LoadWorld(ShippedWorld(files.world));
    const Perturbation perturbation = LoadPerturbation(ShippedWorld(files.perturbation));
    const World physical = ApplyPerturbation(twin, perturbation);
    EXPECT_TRUE(physical.X_physical_virtual.isApprox(perturbation.X_physical_virtual, 0));
    ExpectUnperturbedObjectsMovedByTheOffset(twin, physical, perturbation);
  }
}

TEST(ShippedPhysicalWorlds, HaveObjectsInOneWorldOnly) {
  for (const Shipped& files : kShipped) {
    const World twin = LoadWorld(ShippedWorld(files.world));
    const Perturbation perturbation = LoadPerturbation(ShippedWorld(files.perturbation));
    const World physical = ApplyPerturbation(twin, perturbation);
    ASSERT_FALSE(perturbation.removed_ids.empty()) << files.world;
    ASSERT_FALSE(perturbation.added_boxes.empty() && perturbation.added_cylinders.empty());
    for (const std::string& id : perturbation.removed_ids) {
      EXPECT_NE(twin.ObjectIdOf(1), id);
      bool in_twin = false;
      bool in_physical = false;
      for (InstanceId i = 1; i < 1000; ++i) {
        in_twin = in_twin || twin.ObjectIdOf(i) == id;
        in_physical = in_physical || physical.ObjectIdOf(i) == id;
      }
      EXPECT_TRUE(in_twin) << id;
      EXPECT_FALSE(in_physical) << id;
    }
    EXPECT_FALSE(perturbation.object_errors.empty()) << files.world;
  }
}

TEST(ShippedPhysicalWorlds, ChangeTheAppearance) {
  const World twin = LoadWorld(ShippedWorld("agx_indoor.yaml"));
  const World physical =
      LoadPhysicalWorld(ShippedWorld("agx_indoor.yaml"), ShippedWorld("agx_indoor.physical.yaml"));
  // agx_indoor.physical.yaml: floor overridden, texture_contrast 0.8, lighting, camera.
  EXPECT_FLOAT_EQ(physical.MaterialNamed("floor").base_color.x(), 0.47F);
  EXPECT_DOUBLE_EQ(physical.MaterialNamed("floor").pattern_contrast, 0.35);  // override is final
  EXPECT_DOUBLE_EQ(physical.MaterialNamed("wood").pattern_contrast,
                   0.8 * twin.MaterialNamed("wood").pattern_contrast);
  EXPECT_NEAR(physical.lighting.sun_azimuth_deg, 160 + 2, 1e-9);  // given in V, turned by yaw
  EXPECT_EQ(physical.lighting.sun_elevation_deg, 65);
  EXPECT_EQ(physical.lighting.ambient, 0.4);
  EXPECT_EQ(physical.camera_effects.noise_sigma, 0.01);
  EXPECT_EQ(physical.camera_effects.blur_sigma_px, 0.8);
  EXPECT_EQ(physical.camera_effects.exposure_gain, 1.15);
  EXPECT_EQ(twin.camera_effects.exposure_gain, 1);
  EXPECT_EQ(twin.camera_effects.noise_sigma, 0);
}

// --- a small twin for the mechanics ---------------------------------------------------------

World SmallTwin() {
  return LoadWorldFromString(
      "name: small\n"
      "roads:\n"
      "  - {id: r1, points: [0, 0, 10, 0]}\n"
      "intersections:\n"
      "  - {id: x1, x: 5, y: 0, yaw_deg: 0, size_m: 1}\n"
      "stop_lines:\n"
      "  - {id: s1, road: r1, s_m: 4, lanes: [0]}\n"
      "walls:\n"
      "  - {id: w1, points: [0, 3, 0, 5], height_m: 0.5}\n"
      "boxes:\n"
      "  - {id: b1, x: 1, y: 2, yaw_deg: 90, size: [1, 0.5, 0.4]}\n"
      "  - {id: b2, x: 7, y: 2, size: [1, 1, 1]}\n"
      "cylinders:\n"
      "  - {id: c1, x: 3, y: -2, radius_m: 0.1, height_m: 1}\n"
      "traffic_lights:\n"
      "  - {id: t1, x: 3.9, y: -0.6, yaw_deg: 180, stop_line: s1,\n"
      "     phases: [{state: red, duration_s: 1}]}\n",
      "worlds/small.yaml");
}

Perturbation Offset(double x, double y, double yaw_deg) {
  Perturbation p;
  p.source_path = kPerturbationOrigin;
  p.world_name = "small";
  p.X_physical_virtual = PlanarOffset(x, y, yaw_deg * kDeg);
  return p;
}

TEST(ApplyPerturbation, MovesEveryObjectByTheOffsetAlone) {
  const World twin = SmallTwin();
  const Perturbation p = Offset(0.24, -0.18, 2);
  const World physical = ApplyPerturbation(twin, p);
  ExpectUnperturbedObjectsMovedByTheOffset(twin, physical, p);
  EXPECT_NEAR(physical.lighting.sun_azimuth_deg, twin.lighting.sun_azimuth_deg + 2, 1e-9);
  EXPECT_EQ(physical.name, twin.name);  // nothing else tells the worlds apart
}

TEST(ApplyPerturbation, AppliesObjectErrorsInTheObjectFrameBeforeTheOffset) {
  const World twin = SmallTwin();
  Perturbation p = Offset(0.5, 0, 30);
  // b1 at (1, 2) facing +y: its own +x is the world's +y.
  p.object_errors.push_back({"b1", 0.1, 0.0, 10 * kDeg, 1.0});
  // w1 runs from (0, 3) to (0, 5): its frame is (0, 3) with x along +y, so dy (left) is -x.
  p.object_errors.push_back({"w1", 0.0, 0.05, 0.0, 1.0});
  // A cylinder's frame has the world's axes; its dyaw does nothing.
  p.object_errors.push_back({"c1", 0.02, -0.03, 45 * kDeg, 1.0});
  p.object_errors.push_back({"t1", 0.0, 0.1, 0.0, 1.0});  // t1 faces -x: its left is -y
  const World physical = ApplyPerturbation(twin, p);
  const Eigen::Isometry3d& X = p.X_physical_virtual;

  const Box* b1 = ById(physical.boxes, "b1");
  ExpectPoseMapped(X, Pose2{1, 2.1, 100 * kDeg}, b1->pose, "b1");
  const Wall* w1 = ById(physical.walls, "w1");
  ExpectPointMapped(X, {-0.05, 3}, w1->polyline[0], "w1[0]");
  ExpectPointMapped(X, {-0.05, 5}, w1->polyline[1], "w1[1]");
  ExpectPointMapped(X, {3.02, -2.03}, ById(physical.cylinders, "c1")->center, "c1");
  ExpectPoseMapped(X, Pose2{3.9, -0.7, kPi}, ById(physical.traffic_lights, "t1")->pose, "t1");
  // The others moved by the offset alone.
  ExpectPoseMapped(X, twin.boxes[1].pose, ById(physical.boxes, "b2")->pose, "b2");
}

TEST(ApplyPerturbation, TurnsPolylinesAboutTheirFirstVertexAndScalesAboutIt) {
  const World twin = SmallTwin();
  Perturbation p = Offset(0, 0, 0);
  p.object_errors.push_back({"w1", 0.0, 0.0, 90 * kDeg, 2.0});
  p.object_errors.push_back({"b2", 0.0, 0.0, 0.0, 1.5});
  p.object_errors.push_back({"c1", 0.0, 0.0, 0.0, 0.5});
  p.object_errors.push_back({"x1", 0.0, 0.0, 0.0, 1.2});
  const World physical = ApplyPerturbation(twin, p);
  // w1's frame: origin (0, 3), x along +y. Doubled, then turned left by 90 deg: towards -x.
  const Wall* w1 = ById(physical.walls, "w1");
  EXPECT_NEAR((w1->polyline[0] - Eigen::Vector2d(0, 3)).norm(), 0, kBakeTolerance);
  EXPECT_NEAR((w1->polyline[1] - Eigen::Vector2d(-4, 3)).norm(), 0, kBakeTolerance);
  EXPECT_DOUBLE_EQ(w1->height_m, 1.0);
  EXPECT_EQ(ById(physical.boxes, "b2")->size, Eigen::Vector3d(1.5, 1.5, 1.5));
  EXPECT_DOUBLE_EQ(ById(physical.cylinders, "c1")->radius_m, 0.05);
  EXPECT_DOUBLE_EQ(ById(physical.cylinders, "c1")->height_m, 0.5);
  EXPECT_DOUBLE_EQ(ById(physical.intersections, "x1")->size_m, 1.2);
}

TEST(ApplyPerturbation, StopLinesFollowAPerturbedRoad) {
  const World twin = SmallTwin();
  Perturbation p = Offset(0, 0, 0);
  p.object_errors.push_back({"r1", 0.0, 0.05, 0.0, 1.0});  // road laid 5 cm to its left
  const World physical = ApplyPerturbation(twin, p);
  const StopLine& stop_line = physical.stop_lines.at(0);
  const StopLineSegment segment = StopLineGeometry(*physical.FindRoad("r1"), stop_line);
  EXPECT_NEAR((segment.right_W - Eigen::Vector2d(4, -0.4)).norm(), 0, kRecomputedTolerance);
}

TEST(ApplyPerturbation, RemovesAndAddsObjectsKeepingSharedInstanceIds) {
  const World twin = SmallTwin();
  Perturbation p = Offset(0.1, 0.2, 3);
  p.removed_ids = {"b2"};
  Box parcel;
  parcel.id = "parcel";
  parcel.pose = {2, 2, 0};
  p.added_boxes.push_back(parcel);
  Cylinder cone;
  cone.id = "cone";
  cone.center = {6, -1};
  p.added_cylinders.push_back(cone);
  Wall fence;
  fence.id = "fence";
  fence.polyline = {{0, -3}, {4, -3}};
  p.added_walls.push_back(fence);
  const World physical = ApplyPerturbation(twin, p);

  EXPECT_EQ(ById(physical.boxes, "b2"), nullptr);
  // The twin's ids run 1 (ground) .. 9 (t1); added objects follow: boxes, cylinders, walls.
  EXPECT_EQ(ById(physical.boxes, "parcel")->instance, 10);
  EXPECT_EQ(ById(physical.cylinders, "cone")->instance, 11);
  EXPECT_EQ(ById(physical.walls, "fence")->instance, 12);
  // Added objects are written in V and moved with the rest.
  ExpectPoseMapped(p.X_physical_virtual, parcel.pose, ById(physical.boxes, "parcel")->pose,
                   "parcel");
  ExpectPointMapped(p.X_physical_virtual, fence.polyline[1],
                    ById(physical.walls, "fence")->polyline[1], "fence");
  for (InstanceId id = 1; id <= 9; ++id) {
    if (twin.ObjectIdOf(id) != "b2") {
      EXPECT_EQ(physical.ObjectIdOf(id), twin.ObjectIdOf(id)) << id;
    }
  }
  EXPECT_EQ(physical.ObjectIdOf(ById(twin.boxes, "b2")->instance), "");
}

TEST(ApplyPerturbation, ScalesTextureContrastThenAppliesMaterialOverrides) {
  const World twin = SmallTwin();
  Perturbation p = Offset(0, 0, 0);
  p.texture_contrast = 0.5;
  MaterialOverride asphalt;
  asphalt.name = "asphalt";
  asphalt.base_color = Eigen::Vector3f(0.3F, 0.2F, 0.1F);
  asphalt.pattern_contrast = 0.9;
  p.material_overrides.push_back(asphalt);
  p.lighting.sun_azimuth_deg = 350;
  p.lighting.ambient = 0.1;
  p.camera_effects.gamma = 2.2;
  const Eigen::Isometry3d X = PlanarOffset(0, 0, 20 * kDeg);
  p.X_physical_virtual = X;
  const World physical = ApplyPerturbation(twin, p);
  EXPECT_FLOAT_EQ(physical.MaterialNamed("asphalt").base_color.y(), 0.2F);
  EXPECT_DOUBLE_EQ(physical.MaterialNamed("asphalt").pattern_contrast, 0.9);
  EXPECT_DOUBLE_EQ(physical.MaterialNamed("asphalt").reflectivity,
                   twin.MaterialNamed("asphalt").reflectivity);
  EXPECT_DOUBLE_EQ(physical.MaterialNamed("ground").pattern_contrast,
                   0.5 * twin.MaterialNamed("ground").pattern_contrast);
  EXPECT_NEAR(physical.lighting.sun_azimuth_deg, 10, 1e-9);  // 350 + 20, kept in [0, 360)
  EXPECT_EQ(physical.lighting.ambient, 0.1);
  EXPECT_EQ(physical.lighting.sun_elevation_deg, twin.lighting.sun_elevation_deg);
  EXPECT_EQ(physical.camera_effects.gamma, 2.2);
}

// --- errors against the twin: file, key path and reason --------------------------------------

std::string ApplyError(const Perturbation& p) {
  const World twin = SmallTwin();
  return ConfigErrorOf([&] { (void)ApplyPerturbation(twin, p); });
}

TEST(ApplyPerturbationErrors, UnknownObjectIsNamed) {
  Perturbation p = Offset(0, 0, 0);
  p.object_errors.push_back({"b9", 0.1, 0, 0, 1});
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'object_errors[0].id': no object "
            "with id 'b9' in world 'small'");
  p.object_errors.clear();
  p.removed_ids = {"b1", "b9"};
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'remove[1]': no object with id 'b9' "
            "in world 'small'");
}

TEST(ApplyPerturbationErrors, WrongWorldIsRejected) {
  Perturbation p = Offset(0, 0, 0);
  p.world_name = "mocam_city";
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'world': this perturbation is for "
            "world 'mocam_city', not for world 'small'");
}

TEST(ApplyPerturbationErrors, RemovingAReferencedObjectIsRejected) {
  Perturbation p = Offset(0, 0, 0);
  p.removed_ids = {"r1"};
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'remove[0]': road 'r1' still has "
            "stop line 's1'; remove it too");
  p.removed_ids = {"s1"};
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'remove[0]': stop line 's1' still "
            "has traffic light 't1'; remove it too");
  p.removed_ids = {"r1", "s1", "t1"};
  const World physical = ApplyPerturbation(SmallTwin(), p);
  EXPECT_TRUE(physical.roads.empty());
  EXPECT_TRUE(physical.traffic_lights.empty());
}

TEST(ApplyPerturbationErrors, ErrorsOnStopLinesAndScaledRoadsAreRejected) {
  Perturbation p = Offset(0, 0, 0);
  p.object_errors.push_back({"s1", 0.1, 0, 0, 1});
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'object_errors[0].id': 's1' is a stop "
            "line, which is placed along its road: perturb the road instead");
  p.object_errors = {{"r1", 0, 0, 0, 1.1}};
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'object_errors[0].scale': 'r1' is a "
            "road; roads take dx, dy and dyaw_deg only (scaling would move its "
            "stop lines), got scale 1.1");
}

TEST(ApplyPerturbationErrors, AddedObjectsNeedTheirOwnIdsAndKnownMaterials) {
  Perturbation p = Offset(0, 0, 0);
  Box box;
  box.id = "b1";
  p.added_boxes.push_back(box);
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'add.boxes[0].id': id 'b1' is already "
            "used by an object of world 'small' (added objects need ids of their "
            "own)");
  p.added_boxes.clear();
  Cylinder cylinder;
  cylinder.id = "cone";
  cylinder.material = "orange_plastic";
  p.added_cylinders.push_back(cylinder);
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'add.cylinders[0].material': material "
            "'orange_plastic' is not defined in world 'small'");
  p.added_cylinders = {Cylinder{}, Cylinder{}};
  p.added_cylinders[0].id = "cone";
  p.added_cylinders[1].id = "cone";
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'add.cylinders[1].id': id 'cone' is added twice");
}

TEST(ApplyPerturbationErrors, OverridingAnUndefinedMaterialIsRejected) {
  Perturbation p = Offset(0, 0, 0);
  MaterialOverride change;
  change.name = "marble";
  p.material_overrides.push_back(change);
  EXPECT_EQ(ApplyError(p),
            "worlds/test.physical.yaml: key 'appearance.materials[0].name': "
            "material 'marble' is not defined in world 'small'");
}

TEST(ApplyPerturbationErrors, NonPlanarOffsetBuiltInCodeIsRejected) {
  Perturbation p = Offset(0, 0, 0);
  p.X_physical_virtual.translation().z() = 0.1;
  EXPECT_THAT(ApplyError(p), StartsWith("worlds/test.physical.yaml: key 'offset': the rigid "
                                        "offset must be planar (x, y, yaw)"));
}

// --- reading perturbation files ------------------------------------------------------------

Perturbation Read(const std::string& yaml) {
  return LoadPerturbationFromString(yaml, kPerturbationOrigin);
}

std::string ReadError(const std::string& yaml) {
  return ConfigErrorOf([&] { (void)Read(yaml); });
}

TEST(LoadPerturbation, ReadsEverySection) {
  const Perturbation p = Read(
      "world: small\n"
      "offset: {x: 0.3, y: -0.1, yaw_deg: 2}\n"
      "object_errors:\n"
      "  - {id: b1, dx: 0.01, dy: -0.02, dyaw_deg: 3, scale: 1.1}\n"
      "remove: [b2]\n"
      "add:\n"
      "  boxes: [{id: parcel, x: 1, y: 1, size: [0.2, 0.2, 0.2]}]\n"
      "  cylinders: [{id: cone, x: 2, y: 1, radius_m: 0.05, height_m: 0.15}]\n"
      "  walls: [{id: fence, points: [0, -3, 4, -3]}]\n"
      "appearance:\n"
      "  texture_contrast: 0.7\n"
      "  materials: [{name: asphalt, base_color: [0.1, 0.1, 0.1], reflectivity: 0.2}]\n"
      "  lighting: {sun_azimuth_deg: 200, sun_elevation_deg: 40, ambient: 0.2}\n"
      "  camera: {noise_sigma: 0.02, blur_sigma_px: 1.5, exposure_gain: 0.8, gamma: 1.2}\n");
  EXPECT_EQ(p.source_path, kPerturbationOrigin);
  EXPECT_EQ(p.world_name, "small");
  EXPECT_TRUE(p.X_physical_virtual.isApprox(PlanarOffset(0.3, -0.1, 2 * kDeg), 0));
  ASSERT_EQ(p.object_errors.size(), 1U);
  EXPECT_EQ(p.object_errors[0].dx_m, 0.01);
  EXPECT_EQ(p.object_errors[0].dy_m, -0.02);
  EXPECT_NEAR(p.object_errors[0].dyaw, 3 * kDeg, 1e-15);
  EXPECT_EQ(p.object_errors[0].scale, 1.1);
  EXPECT_EQ(p.removed_ids, (std::vector<std::string>{"b2"}));
  EXPECT_EQ(p.added_boxes.at(0).id, "parcel");
  EXPECT_EQ(p.added_cylinders.at(0).height_m, 0.15);
  EXPECT_EQ(p.added_walls.at(0).polyline.size(), 2U);
  EXPECT_EQ(p.texture_contrast, 0.7);
  ASSERT_EQ(p.material_overrides.size(), 1U);
  EXPECT_TRUE(p.material_overrides[0].base_color.has_value());
  EXPECT_FALSE(p.material_overrides[0].pattern_color.has_value());
  EXPECT_EQ(p.material_overrides[0].reflectivity, 0.2);
  EXPECT_EQ(p.lighting.sun_azimuth_deg, 200);
  EXPECT_EQ(p.lighting.sun_elevation_deg, 40);
  EXPECT_EQ(p.camera_effects.noise_sigma, 0.02);
  EXPECT_EQ(p.camera_effects.blur_sigma_px, 1.5);
  EXPECT_EQ(p.camera_effects.exposure_gain, 0.8);
  EXPECT_EQ(p.camera_effects.gamma, 1.2);
}

TEST(LoadPerturbationErrors, TiltedOrRaisedOffsetIsRejected) {
  EXPECT_EQ(ReadError("world: small\n"
                      "offset:\n"
                      "  x: 0.3\n"
                      "  roll_deg: 1\n"),
            "worlds/test.physical.yaml: key 'offset.roll_deg' (line 4): must be 0, got 1: the "
            "world model is planar (2-D poses on a horizontal ground), so only x, y and yaw_deg "
            "can be baked into it");
  EXPECT_THAT(
      ReadError("world: small\noffset: {z: 0.05}\n"),
      StartsWith("worlds/test.physical.yaml: key 'offset.z' (line 2): must be 0, got 0.05"));
}

TEST(LoadPerturbationErrors, UnknownKeyIsNamed) {
  EXPECT_THAT(ReadError("world: small\nobject_errors:\n  - {id: b1, dz: 0.1}\n"),
              StartsWith("worlds/test.physical.yaml: unknown key 'object_errors[0].dz' (line 3)"));
  EXPECT_THAT(ReadError("world: small\nappearance: {camera: {blur_sigma: 1}}\n"),
              AllOf(StartsWith("worlds/test.physical.yaml: unknown key "
                               "'appearance.camera.blur_sigma' (line 2)"),
                    HasSubstr("did you mean 'blur_sigma_px'?")));
}

TEST(LoadPerturbationErrors, MissingFileIsNamed) {
  EXPECT_EQ(ConfigErrorOf([] {
              (void)LoadPhysicalWorld(ShippedWorld("agx_indoor.yaml"), "/nonexistent/p.yaml");
            }),
            "/nonexistent/p.yaml: configuration file does not exist");
}

TEST(LoadPerturbationErrors, MissingWorldIsNamed) {
  EXPECT_EQ(ReadError("offset: {x: 0.3}\n"),
            "worlds/test.physical.yaml: missing required key 'world' (a string)");
}

TEST(LoadPerturbationErrors, AnObjectIsNamedOnce) {
  EXPECT_EQ(ReadError("world: small\n"
                      "object_errors:\n"
                      "  - {id: b1, dx: 0.01}\n"
                      "remove: [b1]\n"),
            "worlds/test.physical.yaml: key 'remove' (line 4): object 'b1' (element 0) is already "
            "named by 'object_errors[0].id' (an object is perturbed, removed or added, once)");
  EXPECT_EQ(ReadError("world: small\n"
                      "object_errors:\n"
                      "  - {id: b1, dx: 0.01}\n"
                      "  - {id: b1, dy: 0.01}\n"),
            "worlds/test.physical.yaml: key 'object_errors[1].id' (line 4): object 'b1' is "
            "already named by 'object_errors[0].id' (an object is perturbed, removed or added, "
            "once)");
}

TEST(LoadPerturbationErrors, OutOfRangeValuesAreRejected) {
  EXPECT_EQ(
      ReadError("world: small\nobject_errors: [{id: b1, scale: -1}]\n"),
      "worlds/test.physical.yaml: key 'object_errors[0].scale' (line 2): must be > 0, got -1");
  EXPECT_EQ(ReadError("world: small\nappearance: {camera: {exposure_gain: 0}}\n"),
            "worlds/test.physical.yaml: key 'appearance.camera.exposure_gain' (line 2): must be > "
            "0, got 0");
  EXPECT_EQ(ReadError("world: small\nappearance: {texture_contrast: -0.5}\n"),
            "worlds/test.physical.yaml: key 'appearance.texture_contrast' (line 2): must be >= 0, "
            "got -0.5");
  EXPECT_EQ(ReadError("world: small\nadd: {boxes: [{id: p, x: 0, y: 0, size: [0.2, 0, 0.2]}]}\n"),
            "worlds/test.physical.yaml: key 'add.boxes[0].size' (line 2): width must be in (0, 1e+06], got "
            "0");
}

}  // namespace
}  // namespace svr::world
