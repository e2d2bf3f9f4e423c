#include "svr/sim/agent_mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "sim_test_worlds.h"

namespace svr::sim {
namespace {

using world::AgentKind;
using ::testing::HasSubstr;

// Vertices are stored as float: positions agree with the box to float rounding of ~5 m.
constexpr double kFloatTolerance = 1e-6;

// A LIMO-sized car (the scenario default), a full-size car, a squat odd one; the pedestrian
// default, a life-size person and one in a wide box.
const std::vector<Eigen::Vector3d> kVehicleSizes = {{0.32, 0.22, 0.25}, {4.5, 1.8, 1.45}, {1.0, 2.0, 0.5}};
const std::vector<Eigen::Vector3d> kPedestrianSizes = {{0.08, 0.08, 0.22}, {0.3, 0.5, 1.75}, {1.0, 1.0, 0.4}};

Eigen::Vector3d Vertex(const AgentMesh& mesh, std::size_t triangle, int corner) {
  return mesh.vertices[mesh.triangles[triangle][static_cast<std::size_t>(corner)]].cast<double>();
}

Eigen::AlignedBox3d Bounds(const AgentMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  return box;
}

TEST(BuildAgentMesh, VehicleFillsItsSizeBoxAndStaysInsideIt) {
  for (const Eigen::Vector3d& size : kVehicleSizes) {
    const Eigen::AlignedBox3d bounds = Bounds(BuildAgentMesh(AgentKind::kVehicle, size));
    // Lamps and bumpers reach the ends, the wheels' outer faces the sides, the wheels the
    // ground and the roof the top: exactly the box, so the lidar sees the footprint it did.
    const Eigen::Vector3d lo(-size.x() / 2, -size.y() / 2, 0);
    const Eigen::Vector3d hi(size.x() / 2, size.y() / 2, size.z());
    EXPECT_LT((bounds.min() - lo).norm(), kFloatTolerance) << "size " << size.transpose() << ": min " << bounds.min().transpose();
    EXPECT_LT((bounds.max() - hi).norm(), kFloatTolerance) << "size " << size.transpose() << ": max " << bounds.max().transpose();
  }
}

TEST(BuildAgentMesh, PedestrianStandsOnTheGroundReachesTheTopAndStaysInsideTheBox) {
  for (const Eigen::Vector3d& size : kPedestrianSizes) {
    const Eigen::AlignedBox3d bounds = Bounds(BuildAgentMesh(AgentKind::kPedestrian, size));
    const Eigen::AlignedBox3d box(Eigen::Vector3d(-size.x() / 2, -size.y() / 2, 0) - Eigen::Vector3d::Constant(kFloatTolerance),
                                  Eigen::Vector3d(size.x() / 2, size.y() / 2, size.z()) + Eigen::Vector3d::Constant(kFloatTolerance));
    EXPECT_TRUE(box.contains(bounds)) << "size " << size.transpose() << ": " << bounds.min().transpose() << " .. "
                                      << bounds.max().transpose();
    EXPECT_NEAR(bounds.min().z(), 0, kFloatTolerance);
    EXPECT_NEAR(bounds.max().z(), size.z(), kFloatTolerance);
    // Human proportions: shoulders min(w, 0.27 h) wide (arms included).
    EXPECT_NEAR(bounds.sizes().y(), std::min(size.y(), 0.27 * size.z()), kFloatTolerance) << size.transpose();
  }
}

TEST(BuildAgentMesh, TriangleCountsAreTheSumOfTheirSolids) {
  // Vehicle: 4 wheels x (12 side quads 24 + inner cap fan 10 + outer ring 24 + hub fan 10)
  // = 272, lower body 12, cabin (4 faces of frame + glass 10, roof 2, floor 2) 44, two
  // bumpers, four lamps and a grille as boxes 7 x 12 = 84: 412.
  EXPECT_EQ(BuildAgentMesh(AgentKind::kVehicle, kVehicleSizes[0]).triangles.size(), 412U);
  // Pedestrian: 2 shoes 24, then 10-sided limbs of 36 (20 side, 2 x 8 cap): 2 legs, torso,
  // 2 arms, 2 hands, neck = 8 x 36 = 288; head 12 x 8 UV sphere 12 + 6 x 24 + 12 = 168: 480.
  EXPECT_EQ(BuildAgentMesh(AgentKind::kPedestrian, kPedestrianSizes[0]).triangles.size(), 480U);
}

TEST(BuildAgentMesh, EveryPartOfItsKindIsPresentAndNoOther) {
  for (const AgentKind kind : {AgentKind::kVehicle, AgentKind::kPedestrian}) {
    const AgentMesh mesh = BuildAgentMesh(kind, kind == AgentKind::kVehicle ? kVehicleSizes[0] : kPedestrianSizes[0]);
    ASSERT_EQ(mesh.part.size(), mesh.triangles.size());
    ASSERT_EQ(mesh.solid.size(), mesh.triangles.size());
    const std::set<AgentPart> present(mesh.part.begin(), mesh.part.end());
    const std::set<AgentPart> expected(PartsOf(kind).begin(), PartsOf(kind).end());
    EXPECT_EQ(present, expected) << world::ToString(kind);
  }
}

// Each solid is convex, so its vertex mean lies inside it and every outward normal points
// away from that mean.
TEST(BuildAgentMesh, EveryTriangleFacesOutOfItsSolid) {
  for (const AgentKind kind : {AgentKind::kVehicle, AgentKind::kPedestrian}) {
    for (const Eigen::Vector3d& size : kind == AgentKind::kVehicle ? kVehicleSizes : kPedestrianSizes) {
      const AgentMesh mesh = BuildAgentMesh(kind, size);
      std::map<std::uint16_t, std::pair<Eigen::Vector3d, int>> sums;
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        auto& [sum, count] = sums.try_emplace(mesh.solid[t], Eigen::Vector3d::Zero(), 0).first->second;
        for (int k = 0; k < 3; ++k) {
          sum += Vertex(mesh, t, k);
          ++count;
        }
      }
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const Eigen::Vector3d a = Vertex(mesh, t, 0);
        const Eigen::Vector3d b = Vertex(mesh, t, 1);
        const Eigen::Vector3d c = Vertex(mesh, t, 2);
        const auto& [sum, count] = sums[mesh.solid[t]];
        const Eigen::Vector3d normal = (b - a).cross(c - a);
        ASSERT_GT(normal.norm(), 0) << "degenerate triangle " << t;
        EXPECT_GT(normal.normalized().dot((a + b + c) / 3 - sum / count), 0)
            << world::ToString(kind) << " " << size.transpose() << ": triangle " << t << " ("
            << ToString(mesh.part[t]) << ") faces into solid " << mesh.solid[t];
      }
    }
  }
}

// No ray slips through a crack: within a solid every edge is shared by exactly two
// triangles that run along it in opposite directions.
TEST(BuildAgentMesh, EverySolidIsClosed) {
  using Key = std::tuple<long, long, long>;
  const auto key = [](const Eigen::Vector3f& p) {
    return Key(std::lround(p.x() * 1e6), std::lround(p.y() * 1e6), std::lround(p.z() * 1e6));
  };
  for (const AgentKind kind : {AgentKind::kVehicle, AgentKind::kPedestrian}) {
    const AgentMesh mesh = BuildAgentMesh(kind, kind == AgentKind::kVehicle ? kVehicleSizes[1] : kPedestrianSizes[1]);
    std::map<std::tuple<std::uint16_t, Key, Key>, int> directed;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const Key from = key(mesh.vertices[mesh.triangles[t][static_cast<std::size_t>(k)]]);
        const Key to = key(mesh.vertices[mesh.triangles[t][static_cast<std::size_t>((k + 1) % 3)]]);
        ++directed[{mesh.solid[t], from, to}];
      }
    }
    for (const auto& [edge, count] : directed) {
      const auto& [solid, from, to] = edge;
      EXPECT_EQ(count, 1) << world::ToString(kind) << " solid " << solid << ": an edge run twice the same way";
      const auto reverse = directed.find({solid, to, from});
      EXPECT_TRUE(reverse != directed.end() && reverse->second == 1)
          << world::ToString(kind) << " solid " << solid << ": an open edge";
    }
  }
}

TEST(BuildAgentMesh, RejectsANonPositiveSize) {
  const std::string message = testing::InvalidArgumentOf([] { (void)BuildAgentMesh(AgentKind::kVehicle, {0.3, 0, 0.2}); });
  EXPECT_THAT(message, HasSubstr("BuildAgentMesh: size must be finite and > 0 in every axis, got (0.3   0 0.2)"));
}

TEST(AgentPartMaterials, BodyIsTheGivenMaterialTrimAndSkinComeFromTheLivery) {
  world::AgentAppearance appearance;
  appearance.kind = AgentKind::kPedestrian;
  appearance.body = testing::MakeMaterial("coat", 0.3F, 0.25);
  appearance.livery = 2;
  const auto materials = AgentPartMaterials(appearance);
  const world::Livery& livery = world::Liveries(AgentKind::kPedestrian)[2];
  const auto& body = materials[static_cast<std::size_t>(AgentPart::kBody)];
  EXPECT_EQ(body.name, "coat");
  EXPECT_EQ(body.base_color, appearance.body.base_color);
  EXPECT_EQ(body.reflectivity, 0.25);
  const auto& trousers = materials[static_cast<std::size_t>(AgentPart::kTrim)];
  EXPECT_EQ(trousers.name, "coat/trim");
  EXPECT_EQ(trousers.base_color, livery.trim);
  EXPECT_EQ(materials[static_cast<std::size_t>(AgentPart::kSkin)].base_color, livery.skin);
  EXPECT_EQ(materials[static_cast<std::size_t>(AgentPart::kHair)].base_color, livery.hair);
  EXPECT_EQ(materials[static_cast<std::size_t>(AgentPart::kWindow)].name, "coat/window");
}

TEST(AgentPartMaterials, RejectsALiveryOutOfRangeListingTheKindsLiveries) {
  world::AgentAppearance appearance;
  appearance.livery = 7;
  EXPECT_THAT(testing::InvalidArgumentOf([&] { (void)AgentPartMaterials(appearance); }),
              HasSubstr("AgentPartMaterials: livery 7 of a vehicle is out of range [0, 6] (red, white,"));
}

}  // namespace
}  // namespace svr::sim
