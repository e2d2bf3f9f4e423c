#include "svr/sim/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

#include "sim_test_worlds.h"

namespace svr::sim {
namespace {

using testing::GroundWorld;
using testing::InvalidArgumentOf;
using ::testing::HasSubstr;
using testing::kGroundId;
using testing::MakeBox;

// Depth comes from a float32 ray distance times a float32 direction component: ~1e-6 relative.
constexpr double kDepthTolerance = 1e-4;  // m, at depths up to 10 m
// The ray table must invert the distortion to well under a millipixel (the spec); Newton's
// method reaches ~1e-10 px, so this bound has a wide margin and still catches a wrong model.
constexpr double kRoundTripPx = 1e-6;
// An 8-bit channel rounds to the nearest of 255 levels; float shading adds < 1e-6.
constexpr int kByteTolerance = 1;

constexpr world::InstanceId kBoxId = 7;

Eigen::Isometry3d BaseAt(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

// A camera at the base origin looking along the base's +x, tilted down by pitch.
CameraConfig Camera(double pitch_down_rad = 0) {
  CameraConfig c;
  c.X_base_camera = CameraMountLookingForward(Eigen::Vector3d::Zero(), pitch_down_rad);
  return c;
}

// The pixel nearest to where the world point p_world projects, for a camera at X_world_camera.
cv::Point PixelOf(const CameraModel& camera, const Eigen::Isometry3d& X_world_camera,
                  const Eigen::Vector3d& p_world) {
  const Eigen::Vector2d uv = camera.Project(X_world_camera.inverse() * p_world);
  return {static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))};
}

int Byte(double linear) {
  return static_cast<int>(std::lround(std::clamp(linear, 0.0, 1.0) * 255));
}

TEST(CameraModel, PixelOfAKnownBoxShowsItsIdAndTheClosedFormDepth) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", kBoxId, 4, 5, -0.5, 0.5, 1));
  const Scene scene(w);
  const CameraModel camera(Camera());
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 0.5);
  const CameraFrame frame = camera.Render(scene, X_world_base);
  ASSERT_EQ(frame.rgb.type(), CV_8UC3);
  ASSERT_EQ(frame.depth.type(), CV_32FC1);
  ASSERT_EQ(frame.instances.type(), CV_16UC1);
  ASSERT_EQ(frame.rgb.size(), cv::Size(320, 240));

  const Eigen::Isometry3d X_world_camera = X_world_base * camera.config().X_base_camera;
  // Points of the face x = 4: every pixel on it has depth 4 (the optical axis is +x).
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(4, 0, 0.5), Eigen::Vector3d(4, 0.3, 0.7), Eigen::Vector3d(4, -0.4, 0.1)}) {
    const cv::Point px = PixelOf(camera, X_world_camera, p);
    EXPECT_EQ(frame.instances.at<std::uint16_t>(px), kBoxId) << p.transpose();
    EXPECT_NEAR(frame.depth.at<float>(px), 4.0, kDepthTolerance) << p.transpose();
  }
  // Centre pixel (159.5 is between pixels 159 and 160): the ray at (159, 119) is 0.5 px
  // left/up of the axis, still on the face.
  EXPECT_EQ(frame.instances.at<std::uint16_t>(119, 159), kBoxId);
  // Above the box: the sky (depth 0, instance 0); below the horizon left of it: the ground.
  const cv::Point sky = PixelOf(camera, X_world_camera, {4, 0, 1.5});
  EXPECT_EQ(frame.instances.at<std::uint16_t>(sky), world::kNoInstance);
  EXPECT_EQ(frame.depth.at<float>(sky), 0.0F);
  const cv::Point ground = PixelOf(camera, X_world_camera, {3, 1.2, 0});
  EXPECT_EQ(frame.instances.at<std::uint16_t>(ground), kGroundId);
  // That pixel's own ray meets z = 0 at t = 0.5 / -d_z (d in the world); depth = t * r_z.
  const Eigen::Vector3d r = *camera.PixelRay(ground.x, ground.y);
  const Eigen::Vector3d d = X_world_camera.linear() * r;
  EXPECT_NEAR(frame.depth.at<float>(ground), 0.5 / -d.z() * r.z(), kDepthTolerance);
}

// An overscan render's central part is the plain render: the same rays, the margin around.
TEST(CameraModel, OverscanRenderHoldsThePlainRenderInItsCentre) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", kBoxId, 4, 5, -0.5, 0.5, 1));
  const Scene scene(w);
  const CameraModel plain(Camera(0.1));
  const CameraModel overscan(WithOverscan(Camera(0.1), 24));
  ASSERT_EQ(overscan.config().width, 320 + 48);
  ASSERT_EQ(overscan.config().height, 240 + 48);
  const CameraFrame a = plain.Render(scene, BaseAt(0, 0, 0.5));
  const CameraFrame b = overscan.Render(scene, BaseAt(0, 0, 0.5));
  const cv::Rect central(24, 24, 320, 240);
  EXPECT_EQ(cv::norm(b.instances(central), a.instances, cv::NORM_INF), 0.0);
  EXPECT_LT(cv::norm(b.depth(central), a.depth, cv::NORM_INF), kDepthTolerance);
  EXPECT_THAT(InvalidArgumentOf([] { WithOverscan(CameraConfig{}, -1); }),
              HasSubstr("margin_px must be >= 0, got -1"));
}

TEST(CameraModel, RayTableInvertsTheDistortionToSubMillipixel) {
  CameraConfig c = Camera();
  c.k1 = -0.28;
  c.k2 = 0.07;
  c.p1 = 0.0012;
  c.p2 = -0.0008;
  c.k3 = -0.005;
  const CameraModel camera(c);
  EXPECT_EQ(camera.InvalidPixelCount(), 0);
  double worst = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const auto ray = camera.PixelRay(u, v);
      ASSERT_TRUE(ray.has_value()) << u << ", " << v;
      EXPECT_NEAR(ray->norm(), 1.0, 1e-12);
      worst = std::max(worst, (camera.Project(*ray) - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, kRoundTripPx);
  // Distortion really bends the rays: the corner ray differs from the pinhole one.
  const Eigen::Vector3d pinhole =
      Eigen::Vector3d((0 - c.cx) / c.fx, (0 - c.cy) / c.fy, 1).normalized();
  EXPECT_GT((*camera.PixelRay(0, 0) - pinhole).norm(), 1e-2);
  EXPECT_FALSE(camera.PixelRay(-1, 0).has_value());
}

// Sun from +x at 45° elevation; a 1 m tall box at x in [1, 1.5] casts its shadow on the ground
// over x in [0, 1] (|y| < 0.5). A camera 4 m up looks straight down at (0.5, 0, 0).
TEST(CameraModel, ShadowOfABoxDarkensTheGroundBehindItFromTheSun) {
  world::World w = GroundWorld();  // ground: grey 0.5
  w.lighting.sun_azimuth_deg = 0;
  w.lighting.sun_elevation_deg = 45;
  w.lighting.ambient = 0.3;
  w.boxes.push_back(MakeBox("crate", kBoxId, 1, 1.5, -0.5, 0.5, 1));
  const Scene scene(w);
  CameraConfig c = Camera(M_PI / 2);
  const CameraModel shadows(c);
  c.shadows = false;
  const CameraModel no_shadows(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0.5, 0, 4);
  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const CameraFrame frame = shadows.Render(scene, X_world_base);
  const CameraFrame unshadowed = no_shadows.Render(scene, X_world_base);

  const cv::Point in_shadow = PixelOf(shadows, X_world_camera, {0.5, 0, 0});
  const cv::Point in_sun = PixelOf(shadows, X_world_camera, {-0.5, 0, 0});
  ASSERT_EQ(frame.instances.at<std::uint16_t>(in_shadow), kGroundId);
  ASSERT_EQ(frame.instances.at<std::uint16_t>(in_sun), kGroundId);
  // Lambert: 0.5 * (ambient + (1 - ambient) * n.s), n.s = sin 45°; in shadow only ambient.
  const int lit = Byte(0.5 * (0.3 + 0.7 * std::sin(M_PI / 4)));
  const int dark = Byte(0.5 * 0.3);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(frame.rgb.at<cv::Vec3b>(in_sun)[ch], lit, kByteTolerance);
    EXPECT_NEAR(frame.rgb.at<cv::Vec3b>(in_shadow)[ch], dark, kByteTolerance);
    EXPECT_NEAR(unshadowed.rgb.at<cv::Vec3b>(in_shadow)[ch], lit, kByteTolerance);
  }
}

TEST(CameraModel, PixelsThatHitNothingShowTheSkyColour) {
  world::World w = GroundWorld();
  w.lighting.sky_color = Eigen::Vector3f(0.2F, 0.4F, 0.8F);
  const Scene scene(w);
  const CameraModel camera(Camera(-M_PI / 2));  // looking straight up
  const CameraFrame frame = camera.Render(scene, BaseAt(0, 0, 1));
  EXPECT_EQ(cv::countNonZero(frame.instances), 0);
  EXPECT_EQ(cv::countNonZero(frame.depth), 0);
  const cv::Vec3b expected(Byte(0.2), Byte(0.4), Byte(0.8));  // R, G, B order
  EXPECT_EQ(frame.rgb.at<cv::Vec3b>(10, 10), expected);
  EXPECT_EQ(frame.rgb.at<cv::Vec3b>(200, 300), expected);
}

TEST(CameraModel, LaneMarkingsAreVisibleOnTheRoad) {
  world::World w = GroundWorld();  // asphalt 0.2, marking 0.9
  world::Road road;
  road.id = "main";
  road.centerline = {{-10, 0}, {10, 0}};
  road.lane_width_m = 0.5;
  road.marking_width_m = 0.04;
  road.instance = 20;
  w.roads.push_back(road);
  const Scene scene(w);
  const CameraConfig c = Camera(M_PI / 2);
  const CameraModel camera(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 2);
  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const CameraFrame frame = camera.Render(scene, X_world_base);
  // The right edge line is centred at y = -0.48 (4 cm wide: ~5.5 px at 2 m).
  const cv::Point line = PixelOf(camera, X_world_camera, {0.3, -0.48, kMarkingZ});
  const cv::Point asphalt = PixelOf(camera, X_world_camera, {0.3, -0.3, kRoadZ});
  EXPECT_EQ(frame.instances.at<std::uint16_t>(line), 20);
  EXPECT_EQ(frame.instances.at<std::uint16_t>(asphalt), 20);
  const int line_value = frame.rgb.at<cv::Vec3b>(line)[1];
  const int asphalt_value = frame.rgb.at<cv::Vec3b>(asphalt)[1];
  // Same lighting, albedo 0.9 vs 0.2.
  EXPECT_NEAR(static_cast<double>(line_value) / asphalt_value, 0.9 / 0.2, 0.1);
}

TEST(CameraModel, CheckerPatternAlternatesEveryHalfPeriodOnTheGround) {
  world::World w = GroundWorld();
  world::Material& ground = w.materials["ground"];
  ground.pattern = world::Pattern::kChecker;
  ground.pattern_scale_m = 0.2;  // 0.1 m squares
  ground.pattern_color = Eigen::Vector3f(0.1F, 0.1F, 0.1F);
  ground.pattern_contrast = 1;
  w.lighting.sun_elevation_deg = 90;  // n.s = 1: colour = albedo
  const Scene scene(w);
  const CameraConfig c = Camera(M_PI / 2);
  const CameraModel camera(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 2);
  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const CameraFrame frame = camera.Render(scene, X_world_base);
  const auto green = [&](double x, double y) {
    return static_cast<int>(frame.rgb.at<cv::Vec3b>(PixelOf(camera, X_world_camera, {x, y, 0}))[1]);
  };
  EXPECT_NEAR(green(0.05, 0.05), Byte(0.5), kByteTolerance);   // cell (0, 0): base colour
  EXPECT_NEAR(green(0.15, 0.05), Byte(0.1), kByteTolerance);   // cell (1, 0): pattern colour
  EXPECT_NEAR(green(0.15, 0.15), Byte(0.5), kByteTolerance);   // cell (1, 1)
  EXPECT_NEAR(green(-0.05, 0.05), Byte(0.1), kByteTolerance);  // cell (-1, 0)
}

TEST(CameraModel, AgentIsRenderedAtThePoseSetLast) {
  Scene scene(GroundWorld());
  const AgentHandle agent =
      scene.AddAgent({0.4, 0.3, 0.2}, testing::MakeMaterial("car", 0.9F, 1), 33);
  const CameraConfig c = Camera(M_PI / 2);
  const CameraModel camera(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 2);
  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const cv::Point left = PixelOf(camera, X_world_camera, {0, 0.6, 0.2});
  const cv::Point right = PixelOf(camera, X_world_camera, {0, -0.6, 0.2});
  scene.SetAgentPose(agent, BaseAt(0, 0.6, 0));
  CameraFrame frame = camera.Render(scene, X_world_base);
  EXPECT_EQ(frame.instances.at<std::uint16_t>(left), 33);
  EXPECT_EQ(frame.instances.at<std::uint16_t>(right), kGroundId);
  EXPECT_NEAR(frame.depth.at<float>(left), 1.8, kDepthTolerance);  // its top, 0.2 m up
  scene.SetAgentPose(agent, BaseAt(0, -0.6, 0));
  frame = camera.Render(scene, X_world_base);
  EXPECT_EQ(frame.instances.at<std::uint16_t>(left), kGroundId);
  EXPECT_EQ(frame.instances.at<std::uint16_t>(right), 33);
}

// Seen from behind and to the side, a car shows its paint, glass, lamps, bumper and wheels:
// several colours inside its instance mask where the box of its size shows one, while its
// mask stays close to the box's (the mesh fills the box less the cabin's taper and the space
// round the wheels). Full ambient light makes each pixel its part's albedo exactly.
TEST(CameraModel, VehicleMeshShowsSeveralPartsOverAboutTheBoxesArea) {
  world::World w = GroundWorld();
  w.lighting.ambient = 1;
  const world::Material paint = testing::MakeMaterial("car", 0.9F, 1);
  world::AgentAppearance car;
  car.size = {0.32, 0.22, 0.25};
  car.body = paint;
  Scene mesh_scene(w);
  Scene box_scene(w);
  const Eigen::Isometry3d X_world_car = BaseAt(1.0, 0.25, 0, 0.4);
  mesh_scene.SetAgentPose(mesh_scene.AddAgent(car, 33), X_world_car);
  box_scene.SetAgentPose(box_scene.AddAgent(car.size, paint, 33), X_world_car);
  const CameraModel camera(Camera(0.2));
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 0.35);

  // Distinct colours in the agent's mask, counting those of at least 5 pixels (antialiasing
  // does not exist here, but a part seen edge-on may give a stray pixel).
  const auto mask_colours = [&](const Scene& scene, int* area) {
    const CameraFrame frame = camera.Render(scene, X_world_base);
    std::map<std::array<int, 3>, int> counts;
    *area = 0;
    for (int v = 0; v < frame.rgb.rows; ++v) {
      for (int u = 0; u < frame.rgb.cols; ++u) {
        if (frame.instances.at<std::uint16_t>(v, u) != 33) continue;
        const cv::Vec3b c = frame.rgb.at<cv::Vec3b>(v, u);
        ++counts[{c[0], c[1], c[2]}];
        ++*area;
      }
    }
    int colours = 0;
    for (const auto& [colour, count] : counts) colours += count >= 5 ? 1 : 0;
    return colours;
  };
  int box_area = 0;
  int mesh_area = 0;
  EXPECT_EQ(mask_colours(box_scene, &box_area), 1);
  EXPECT_GE(mask_colours(mesh_scene, &mesh_area), 5);  // paint, glass, lamps, bumper, tyres
  ASSERT_GT(box_area, 2000);  // about 0.3 m wide at 1 m: ~90 px across
  EXPECT_NEAR(static_cast<double>(mesh_area) / box_area, 1.0, 0.4) << mesh_area << " vs " << box_area;
}

// Emission e keeps e of the albedo whatever the light: in a tower's shadow (shade = ambient)
// an emissive patch of albedo 0.8 shows 0.8 (0.5 + 0.5 x 0.2) = 0.48, a plain one 0.8 x 0.2.
TEST(CameraModel, EmissionShowsItsShareOfTheAlbedoInTheShade) {
  world::World w = GroundWorld();
  w.lighting.sun_azimuth_deg = 0;  // from +x, 45° up: the tower's shadow covers x in [-2.5, 0.5]
  w.lighting.sun_elevation_deg = 45;
  w.lighting.ambient = 0.2;
  w.boxes.push_back(MakeBox("tower", kBoxId, 0.5, 1.5, -5, 5, 3));
  world::Material lamp = testing::MakeMaterial("lamp", 0.8F, 1);
  lamp.emission = 0.5;
  Scene scene(w);
  const AgentHandle emissive = scene.AddAgent({0.4, 0.4, 0.1}, lamp, 31);
  const AgentHandle plain = scene.AddAgent({0.4, 0.4, 0.1}, testing::MakeMaterial("plain", 0.8F, 1), 32);
  scene.SetAgentPoses({{emissive, BaseAt(0, 0.5, 0)}, {plain, BaseAt(0, -0.5, 0)}});
  const CameraConfig c = Camera(M_PI / 2);
  const CameraModel camera(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 2);
  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const CameraFrame frame = camera.Render(scene, X_world_base);
  const cv::Point lit_patch = PixelOf(camera, X_world_camera, {0, 0.5, 0.1});
  const cv::Point plain_patch = PixelOf(camera, X_world_camera, {0, -0.5, 0.1});
  ASSERT_EQ(frame.instances.at<std::uint16_t>(lit_patch), 31);
  ASSERT_EQ(frame.instances.at<std::uint16_t>(plain_patch), 32);
  EXPECT_NEAR(frame.rgb.at<cv::Vec3b>(lit_patch)[0], Byte(0.8 * (0.5 + 0.5 * 0.2)), kByteTolerance);
  EXPECT_NEAR(frame.rgb.at<cv::Vec3b>(plain_patch)[0], Byte(0.8 * 0.2), kByteTolerance);
}

TEST(CameraModel, CameraEffectsApplyExposureThenGamma) {
  world::World w = GroundWorld();
  w.lighting.sun_elevation_deg = 90;
  w.lighting.ambient = 0.2;
  w.camera_effects.exposure_gain = 1.5;
  w.camera_effects.gamma = 2.0;
  const Scene scene(w);
  const CameraModel camera(Camera(M_PI / 2));
  const CameraFrame frame = camera.Render(scene, BaseAt(0, 0, 2));
  // Ground 0.5 under a zenith sun: 0.5 linear, x1.5 = 0.75, ^(1/2) = 0.866.
  EXPECT_NEAR(frame.rgb.at<cv::Vec3b>(120, 160)[0], Byte(std::sqrt(0.75)), kByteTolerance);
}

TEST(CameraModel, SameSeedAndFrameGiveIdenticalImagesOtherSeedsOtherNoise) {
  world::World w = GroundWorld();
  w.boxes.push_back(MakeBox("crate", kBoxId, 3, 4, -0.5, 0.5, 1));
  w.camera_effects.noise_sigma = 0.02;
  w.camera_effects.blur_sigma_px = 0.7;
  w.camera_effects.exposure_gain = 1.2;
  w.camera_effects.gamma = 2.2;
  const Scene scene(w);
  CameraConfig c = Camera(0.2);
  c.threads = 1;
  const CameraModel one_thread(c);
  c.threads = 2;
  const CameraModel two_threads(c);
  c.seed = 99;
  const CameraModel other_seed(c);
  const Eigen::Isometry3d X_world_base = BaseAt(0, 0, 0.5);
  const auto same = [](const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return false;
    const cv::Mat diff = a != b;  // per channel, 255 where they differ
    return cv::countNonZero(diff.reshape(1)) == 0;
  };
  const CameraFrame a = one_thread.Render(scene, X_world_base, 5);
  const CameraFrame b = two_threads.Render(scene, X_world_base, 5);
  EXPECT_TRUE(same(a.rgb, b.rgb));
  EXPECT_TRUE(same(a.depth, b.depth));
  EXPECT_TRUE(same(a.instances, b.instances));
  EXPECT_FALSE(same(a.rgb, other_seed.Render(scene, X_world_base, 5).rgb));
  EXPECT_FALSE(same(a.rgb, two_threads.Render(scene, X_world_base, 6).rgb));
  // Noise changes colours only: depth and instances stay exact.
  EXPECT_TRUE(same(a.depth, other_seed.Render(scene, X_world_base, 5).depth));
}

TEST(CameraMount, LookingForwardMapsTheOpticalAxesOntoTheBase) {
  const Eigen::Isometry3d X = CameraMountLookingForward({0.1, 0, 0.3});
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(X.translation().isApprox(Eigen::Vector3d(0.1, 0, 0.3)));
  // Pitched down by 30°: the optical axis points forward and 30° down.
  const Eigen::Isometry3d down = CameraMountLookingForward({0, 0, 0}, M_PI / 6);
  EXPECT_TRUE((down.linear() * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d(std::cos(M_PI / 6), 0, -std::sin(M_PI / 6))));
}

TEST(CameraConfig, ValidateNamesTheOffendingFieldAndValue) {
  CameraConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.fx = -1;
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }),
              HasSubstr("CameraConfig: fx must be finite and > 0, got -1"));
  c = CameraConfig();
  c.far_m = 0.01;
  EXPECT_THAT(InvalidArgumentOf([&] { c.Validate(); }), HasSubstr("CameraConfig: far_m must be"));
  c = CameraConfig();
  c.width = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { CameraModel camera(c); }),
              HasSubstr("CameraConfig: width must be in [1, 16384], got 0"));
  world::World w = GroundWorld();
  w.camera_effects.gamma = 0;
  EXPECT_THAT(InvalidArgumentOf([&] { Scene scene(w); }), HasSubstr("camera_effects"));
}

}  // namespace
}  // namespace svr::sim
