// The DVSN pipeline on a rendered view of the MoCAM twin and a "real" image made from it by a
// known drift and the physical world's camera effects: registration, MAAF, segmentation,
// compositing and the report; fallbacks across frames; bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/synthesis/synthesizer.h"
#include "test_images.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const cv::Matx33d kDrift(1.0, 0.004, 3.6, -0.004, 1.0, -2.4, 0, 0, 1);

double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat both;
  cv::Mat either;
  cv::bitwise_and(a, b, both);
  cv::bitwise_or(a, b, either);
  return static_cast<double>(cv::countNonZero(both)) / std::max(1, cv::countNonZero(either));
}

struct Scene {
  test::RenderedView view;
  std::uint16_t object_id = 0;
  cv::Mat real_rgb;
  cv::Mat true_mask;  // the object's mask warped by the true drift
};

const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    s.view = test::RenderMocamViewWithInstances();
    // The object: the largest instance covering under 5 % of the image (a building, not the
    // ground or the road).
    std::map<std::uint16_t, int> pixels;
    for (auto it = s.view.instances.begin<std::uint16_t>(); it != s.view.instances.end<std::uint16_t>(); ++it) {
      ++pixels[*it];
    }
    int best = 0;
    for (const auto& [id, count] : pixels) {
      if (id != 0 && count < 320 * 240 / 20 && count > best) {
        best = count;
        s.object_id = id;
      }
    }
    cv::Mat warped = test::Warp(s.view.rgb, kDrift);
    warped.convertTo(s.real_rgb, CV_8UC3, 0.85, 6);  // another exposure
    const cv::Mat mask = (s.view.instances == s.object_id);
    cv::Mat warped_mask = test::Warp(mask, kDrift);
    s.true_mask = warped_mask > 127;
    return s;
  }();
  return scene;
}

SynthesisConfig Config(MatcherKind kind) {
  SynthesisConfig config;
  config.matcher.kind = kind;
  config.camera = test::RobotCameraIntrinsics();
  return config;
}

SynthesisInput Input(const Scene& s) {
  SynthesisInput in;
  in.real_rgb = s.real_rgb;
  in.virtual_rgb = s.view.rgb;
  in.virtual_instances = s.view.instances;
  in.virtual_object_ids = {s.object_id};
  in.actions = {{0.5, 0.0}};
  return in;
}

TEST(Synthesizer, NcPastesTheObjectWhereTheDriftPutsIt) {
  const Scene& s = GetScene();
  ASSERT_GT(cv::countNonZero(s.true_mask), 500);
  SynthesisConfig config = Config(MatcherKind::kNc);
  config.use_motion_filter = false;  // the object is a building beside the road, off the path
  Synthesizer synthesizer(config);
  const SynthesisResult r = synthesizer.Synthesize(Input(s));
  const SynthesisReport& report = r.report;
  EXPECT_EQ(report.matcher, "nc");
  EXPECT_FALSE(report.motion_filter_applied);
  EXPECT_EQ(report.matches_after_filter, report.matches_before_filter - report.matches_on_objects);
  EXPECT_GE(report.inliers, 15);
  EXPECT_EQ(report.transform_source, TransformSource::kEstimated);
  EXPECT_EQ(report.rejection, TransformRejection::kAccepted);
  // Identity would give 0.6 here (3.6 px of drift on a building ~30 px wide).
  EXPECT_GT(IoU(r.object_mask, s.true_mask), 0.95)
      << "reprojection error "
      << test::RmsReprojectionError(report.H_real_virtual, kDrift, {320, 240}) << " px";
  EXPECT_GT(report.times.total_ms, 0);
  EXPECT_GE(report.times.total_ms, report.times.match_ms + report.times.composite_ms);
  ASSERT_EQ(r.ar_rgb.size(), s.real_rgb.size());
}

TEST(Synthesizer, NcWithMaafRegistersTheRegionOfThePath) {
  const Scene& s = GetScene();
  Synthesizer synthesizer(Config(MatcherKind::kNc));
  const SynthesisReport report = synthesizer.Synthesize(Input(s)).report;
  EXPECT_TRUE(report.motion_filter_applied);
  ASSERT_TRUE(report.roi.has_value());
  // The matcher was told the RoI: nearly all it returns is inside (refinement may move a
  // match a few px across the border).
  EXPECT_LE(report.matches_after_filter, report.matches_before_filter);
  EXPECT_GE(report.matches_after_filter * 10, report.matches_before_filter * 9);
  ASSERT_EQ(report.transform_source, TransformSource::kEstimated);
  // Within the RoI (where MAAF fits the transform) the drift is recovered to half a pixel.
  double sum = 0;
  int n = 0;
  for (int y = 0; y < 240; y += 8) {
    for (int x = 0; x < 320; x += 8) {
      if (!report.roi->Contains(cv::Point2f(static_cast<float>(x), static_cast<float>(y)))) continue;
      const cv::Vec3d a = report.H_real_virtual * cv::Vec3d(x, y, 1);
      const cv::Vec3d b = kDrift * cv::Vec3d(x, y, 1);
      sum += std::pow(a[0] / a[2] - b[0] / b[2], 2) + std::pow(a[1] / a[2] - b[1] / b[2], 2);
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(std::sqrt(sum / n), 0.5) << report.inliers << " inliers of " << report.matches_after_filter;
}

TEST(Synthesizer, FitsTheRoiModelToMatchesInTheRoiAndTheModelToTheWholeImage) {
  const Scene& s = GetScene();
  const SynthesisReport in_roi = Synthesizer(Config(MatcherKind::kNc)).Synthesize(Input(s)).report;
  ASSERT_TRUE(in_roi.motion_filter_applied);
  EXPECT_EQ(in_roi.transform_model, TransformModel::kSimilarity);  // the default roi_model
  ASSERT_EQ(in_roi.transform_source, TransformSource::kEstimated);
  EXPECT_EQ(in_roi.H_real_virtual(2, 0), 0.0);
  EXPECT_EQ(in_roi.H_real_virtual(2, 1), 0.0);
  SynthesisConfig whole = Config(MatcherKind::kNc);
  whole.use_motion_filter = false;
  EXPECT_EQ(Synthesizer(whole).Synthesize(Input(s)).report.transform_model, TransformModel::kHomography);
  SynthesisConfig roi_homography = Config(MatcherKind::kNc);
  roi_homography.transform.roi_model = TransformModel::kHomography;
  EXPECT_EQ(Synthesizer(roi_homography).Synthesize(Input(s)).report.transform_model,
            TransformModel::kHomography);
}

// A virtual object is not in the real image: matches on it are left out of the fit.
TEST(Synthesizer, LeavesOutTheMatchesOnTheVirtualObjects) {
  const Scene& s = GetScene();
  SynthesisConfig config = Config(MatcherKind::kNc);
  config.use_motion_filter = false;
  config.object_match_margin_px = 0;
  // The left third of the image stands in for a large virtual object.
  cv::Mat object_mask(240, 320, CV_8UC1, cv::Scalar(0));
  object_mask(cv::Rect(0, 0, 107, 240)).setTo(255);
  cv::Mat virtual_gray;
  cv::Mat real_gray;
  cv::cvtColor(s.view.rgb, virtual_gray, cv::COLOR_RGB2GRAY);
  cv::cvtColor(s.real_rgb, real_gray, cv::COLOR_RGB2GRAY);
  int on_object = 0;
  const Correspondences all = MakeMatcher(config.matcher)->Match(virtual_gray, real_gray);
  for (const Correspondence& m : all) on_object += std::lround(m.virtual_px.x) < 107 ? 1 : 0;
  ASSERT_GT(on_object, 10) << "the scene has matches on the left third";

  const SynthesisReport excluded = Synthesizer(config).Register(s.view.rgb, s.real_rgb, {}, object_mask);
  EXPECT_EQ(excluded.matches_before_filter, static_cast<int>(all.size()));
  EXPECT_EQ(excluded.matches_on_objects, on_object);
  EXPECT_EQ(excluded.matches_after_filter, static_cast<int>(all.size()) - on_object);

  config.object_match_margin_px = 10;  // a wider band around the object goes too
  EXPECT_GT(Synthesizer(config).Register(s.view.rgb, s.real_rgb, {}, object_mask).matches_on_objects, on_object);
  config.exclude_object_matches = false;
  const SynthesisReport kept = Synthesizer(config).Register(s.view.rgb, s.real_rgb, {}, object_mask);
  EXPECT_EQ(kept.matches_on_objects, 0);
  EXPECT_EQ(kept.matches_after_filter, static_cast<int>(all.size()));
  config.exclude_object_matches = true;
  EXPECT_THAT([&] { Synthesizer(config).Register(s.view.rgb, s.real_rgb, {}, object_mask(cv::Rect(0, 0, 10, 10))); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_object_mask")));
  config.object_match_margin_px = -1;
  EXPECT_THAT([&] { Synthesizer bad(config); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("object_match_margin_px must be in [0, 64], got -1")));
}

TEST(Synthesizer, NoneFusesDirectly) {
  const Scene& s = GetScene();
  Synthesizer synthesizer(Config(MatcherKind::kNone));
  const SynthesisResult r = synthesizer.Synthesize(Input(s));
  EXPECT_EQ(r.report.transform_source, TransformSource::kNotRequested);
  EXPECT_EQ(r.report.H_real_virtual, cv::Matx33d::eye());
  EXPECT_FALSE(r.report.motion_filter_applied);
  const cv::Mat unwarped = (s.view.instances == s.object_id);
  EXPECT_EQ(IoU(r.object_mask, unwarped), 1.0);
}

TEST(Synthesizer, FallsBackToThePreviousTransformThenToIdentityAndSaysSo) {
  const Scene& s = GetScene();
  SynthesisConfig config = Config(MatcherKind::kNc);
  config.transform.max_fallback_age_frames = 1;
  Synthesizer synthesizer(config);
  const SynthesisReport good = synthesizer.Synthesize(Input(s)).report;
  ASSERT_EQ(good.transform_source, TransformSource::kEstimated);
  SynthesisInput blank = Input(s);
  blank.real_rgb = cv::Mat(240, 320, CV_8UC3, cv::Scalar(30, 30, 30));  // camera covered
  const SynthesisReport first = synthesizer.Synthesize(blank).report;
  EXPECT_EQ(first.transform_source, TransformSource::kPreviousTransform);
  EXPECT_NE(first.rejection, TransformRejection::kAccepted);
  EXPECT_EQ(first.H_real_virtual, good.H_real_virtual);
  const SynthesisReport second = synthesizer.Synthesize(blank).report;
  EXPECT_EQ(second.transform_source, TransformSource::kIdentity);
  EXPECT_EQ(second.H_real_virtual, cv::Matx33d::eye());
}

TEST(Synthesizer, SetCameraTakesNewIntrinsicsAndForgetsThePreviousTransform) {
  const Scene& s = GetScene();
  SynthesisConfig config = Config(MatcherKind::kNc);
  Synthesizer synthesizer(config);
  ASSERT_EQ(synthesizer.Synthesize(Input(s)).report.transform_source, TransformSource::kEstimated);
  MountedCamera invalid = config.camera;
  invalid.fx = 0;
  EXPECT_THROW(synthesizer.SetCamera(invalid), std::invalid_argument);
  EXPECT_EQ(synthesizer.config().camera.fx, config.camera.fx) << "a refused camera changes nothing";
  MountedCamera other = config.camera;
  other.fx = other.fy = config.camera.fx * 1.1;
  synthesizer.SetCamera(other);
  EXPECT_EQ(synthesizer.config().camera.fx, other.fx);
  // A covered camera: with the previous transform forgotten the fallback is the identity.
  SynthesisInput blank = Input(s);
  blank.real_rgb = cv::Mat(240, 320, CV_8UC3, cv::Scalar(30, 30, 30));
  EXPECT_EQ(synthesizer.Synthesize(blank).report.transform_source, TransformSource::kIdentity);
  MountedCamera smaller = config.camera;
  smaller.width = 160;
  smaller.height = 120;
  synthesizer.SetCamera(smaller);
  EXPECT_THAT([&] { synthesizer.Synthesize(Input(s)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("images are 320x240 but the camera is 160x120")));
}

TEST(Synthesizer, RejectsBadInputWithClearMessages) {
  const Scene& s = GetScene();
  Synthesizer synthesizer(Config(MatcherKind::kNc));
  SynthesisInput no_actions = Input(s);
  no_actions.actions.clear();
  EXPECT_THAT([&] { synthesizer.Synthesize(no_actions); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the motion filter needs the latest actions")));
  SynthesisInput small = Input(s);
  small.real_rgb = s.real_rgb(cv::Rect(0, 0, 160, 120)).clone();
  EXPECT_THAT([&] { synthesizer.Synthesize(small); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("images are 160x120 but the camera is 320x240")));
  SynthesisInput gray = Input(s);
  gray.virtual_rgb = cv::Mat(240, 320, CV_8UC1);
  EXPECT_THAT([&] { synthesizer.Synthesize(gray); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_rgb must be CV_8UC3, got CV_8UC1")));
  SynthesisInput empty = Input(s);
  empty.real_rgb = cv::Mat();
  EXPECT_THAT([&] { synthesizer.Synthesize(empty); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("real_rgb is empty")));
  SynthesisConfig wrong_camera = Config(MatcherKind::kNc);
  wrong_camera.camera.width = 640;
  Synthesizer mismatched(wrong_camera);
  EXPECT_THAT([&] { mismatched.Synthesize(Input(s)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("images are 320x240 but the camera is 640x240")));
  SynthesisConfig invalid = Config(MatcherKind::kNc);
  invalid.transform.confidence = 1.0;
  EXPECT_THAT([&] { Synthesizer bad(invalid); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("confidence must be in (0, 1), got 1")));
}

SynthesisInput InputOf(const test::BoxViews& views) {
  SynthesisInput input;
  input.real_rgb = views.real_rgb;
  input.virtual_rgb = views.virtual_rgb;
  input.virtual_instances = views.virtual_instances;
  input.virtual_depth = views.virtual_depth;
  input.virtual_object_ids = {views.box_instance};
  return input;
}

// @p better_iou is over 0.9 and above @p worse_iou by more than @p margin.
void ExpectBetter(double better_iou, double worse_iou, double margin, const char* what) {
  std::printf("%s: IoU %.3f against %.3f\n", what, better_iou, worse_iou);
  EXPECT_GT(better_iou, 0.9) << what;
  EXPECT_LT(worse_iou, better_iou - margin) << what;
}

// Overscan: the real camera is turned 3 deg right of the virtual one, so an object at the
// virtual image's right border is whole in the real image. Registered from the central part
// alone, the warp has nothing to fill that part of the object with.
TEST(Synthesizer, OverscanPastesTheWholeOfAnObjectCutByTheImageBorder) {
  constexpr int kOverscan = 32;
  const test::BoxViews views = test::RenderBoxViews({-5.0, -0.675, 0.0}, {-5.0, -0.675, -3.0 * M_PI / 180},
                                                    -3.98, -0.675 - 0.55, kOverscan);
  ASSERT_GT(cv::countNonZero(views.truth_mask), 800);
  SynthesisConfig config = Config(MatcherKind::kNc);
  config.use_motion_filter = false;
  const SynthesisInput with_overscan = InputOf(views);
  const cv::Rect central(kOverscan, kOverscan, 320, 240);
  SynthesisInput central_only = with_overscan;
  central_only.virtual_rgb = views.virtual_rgb(central).clone();
  central_only.virtual_instances = views.virtual_instances(central).clone();
  central_only.virtual_depth = views.virtual_depth(central).clone();
  const SynthesisResult whole = Synthesizer(config).Synthesize(with_overscan);
  const SynthesisResult cut = Synthesizer(config).Synthesize(central_only);
  EXPECT_EQ(whole.report.overscan_px, kOverscan);
  EXPECT_EQ(cut.report.overscan_px, 0);
  ASSERT_EQ(whole.report.transform_source, TransformSource::kEstimated);
  ASSERT_EQ(cut.report.transform_source, TransformSource::kEstimated);
  ExpectBetter(IoU(whole.object_mask, views.truth_mask), IoU(cut.object_mask, views.truth_mask), 0.1,
               "with the overscan, against the central part only");
}

// Depth warp: the real camera 4 cm right of the virtual one and a box 0.8 m ahead. The box
// moves by ~11 px, the background it is matched on by less: one homography puts the box
// between the two; the camera motion and the box's depth put it where it is.
TEST(Synthesizer, DepthWarpPastesANearObjectWhereItsParallaxPutsIt) {
  const test::BoxViews views =
      test::RenderBoxViews({-5.0, -0.675, 0.0}, {-5.0, -0.675 - 0.04, 0.0}, -5.0 + 0.12 + 0.8 + 0.16, -0.675, 0);
  ASSERT_GT(cv::countNonZero(views.truth_mask), 2000);
  const SynthesisInput input = InputOf(views);
  SynthesisConfig config = Config(MatcherKind::kNc);
  config.use_motion_filter = false;
  config.depth_warp = false;
  const SynthesisResult one_transform = Synthesizer(config).Synthesize(input);
  config.depth_warp = true;
  const SynthesisResult depth_warp = Synthesizer(config).Synthesize(input);
  EXPECT_FALSE(one_transform.report.depth_warp_applied);
  EXPECT_TRUE(one_transform.report.object_warps.empty());
  ASSERT_TRUE(depth_warp.report.depth_warp_applied) << ToString(depth_warp.report.motion_rejection);
  EXPECT_EQ(depth_warp.report.motion_source, TransformSource::kEstimated);
  ASSERT_EQ(depth_warp.report.object_warps.size(), 1U);
  EXPECT_EQ(depth_warp.report.object_warps[0].instance_id, views.box_instance);
  // x_real = x_virtual - 4 cm along the optical frame's x (right).
  EXPECT_LT(cv::norm(depth_warp.report.motion.t_real_virtual - cv::Vec3d(-0.04, 0, 0)), 0.01)
      << depth_warp.report.motion.t_real_virtual;
  ExpectBetter(IoU(depth_warp.object_mask, views.truth_mask), IoU(one_transform.object_mask, views.truth_mask),
               0.05, "with the depth warp, against one transform");
}

TEST(Synthesizer, RefusesAVirtualImageThatIsNotAnOverscanOfTheReal) {
  const Scene& s = GetScene();
  Synthesizer synthesizer(Config(MatcherKind::kNone));
  SynthesisInput odd = Input(s);
  cv::copyMakeBorder(s.view.rgb, odd.virtual_rgb, 4, 4, 6, 6, cv::BORDER_CONSTANT);
  cv::copyMakeBorder(s.view.instances, odd.virtual_instances, 4, 4, 6, 6, cv::BORDER_CONSTANT);
  EXPECT_THAT([&] { synthesizer.Synthesize(odd); },
              ThrowsMessage<std::invalid_argument>(HasSubstr(
                  "the virtual image is 332x248 and the real image 320x240; the virtual one must be as large or "
                  "larger by the same even number of px in width and height")));
  SynthesisInput no_depth_match = Input(s);
  no_depth_match.virtual_depth = cv::Mat(100, 100, CV_32FC1, 1.0F);
  EXPECT_THAT([&] { synthesizer.Synthesize(no_depth_match); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_depth")));
  // A proper overscan with matcher none: the virtual image's central part lands on the real.
  SynthesisInput overscan = Input(s);
  cv::copyMakeBorder(s.view.rgb, overscan.virtual_rgb, 8, 8, 8, 8, cv::BORDER_CONSTANT);
  cv::copyMakeBorder(s.view.instances, overscan.virtual_instances, 8, 8, 8, 8, cv::BORDER_CONSTANT);
  const SynthesisResult shifted = synthesizer.Synthesize(overscan);
  const SynthesisResult plain = synthesizer.Synthesize(Input(s));
  EXPECT_EQ(shifted.report.H_real_virtual, cv::Matx33d(1, 0, -8, 0, 1, -8, 0, 0, 1));
  EXPECT_EQ(cv::norm(shifted.ar_rgb, plain.ar_rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(shifted.object_mask, plain.object_mask, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace svr::synthesis
