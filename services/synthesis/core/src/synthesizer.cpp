#include "svr/synthesis/synthesizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "image_checks.h"

namespace svr::synthesis {
namespace {

using Clock = std::chrono::steady_clock;

double MsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

/// @p matches without those whose virtual point is on @p near_objects (CV_8UC1, nonzero).
Correspondences DropOnObjects(const Correspondences& matches, const cv::Mat& near_objects) {
  Correspondences kept;
  kept.reserve(matches.size());
  for (const Correspondence& m : matches) {
    const int u = std::clamp(static_cast<int>(std::lround(m.virtual_px.x)), 0, near_objects.cols - 1);
    const int v = std::clamp(static_cast<int>(std::lround(m.virtual_px.y)), 0, near_objects.rows - 1);
    if (near_objects.at<std::uint8_t>(v, u) == 0) kept.push_back(m);
  }
  return kept;
}

}  // namespace

int OverscanOf(cv::Size virtual_image, cv::Size real_image) {
  const int dx = virtual_image.width - real_image.width;
  const int dy = virtual_image.height - real_image.height;
  if (dx < 0 || dx != dy || dx % 2 != 0) {
    throw std::invalid_argument("the virtual image is " + std::to_string(virtual_image.width) + "x" +
                                std::to_string(virtual_image.height) + " and the real image " +
                                std::to_string(real_image.width) + "x" + std::to_string(real_image.height) +
                                "; the virtual one must be as large or larger by the same even number of "
                                "px in width and height (an overscan margin on every side)");
  }
  return dx / 2;
}

SynthesisConfig WithoutRegistration(SynthesisConfig base) {
  base.matcher.kind = MatcherKind::kNone;
  base.use_motion_filter = false;
  return base;
}

SynthesisConfig WithSvrRegistration(SynthesisConfig base) {
  base.matcher.kind = MatcherKind::kNc;
  base.use_motion_filter = true;
  return base;
}

void SynthesisConfig::Validate() const {
  if (object_match_margin_px < 0 || object_match_margin_px > 64) {
    throw std::invalid_argument("SynthesisConfig.object_match_margin_px must be in [0, 64], got " +
                                std::to_string(object_match_margin_px));
  }
  matcher.Validate();
  motion_filter.Validate();
  camera.Validate();
  transform.Validate();
  compositor.Validate();
  camera_motion.Validate();
}

Synthesizer::Synthesizer(SynthesisConfig config, std::unique_ptr<Segmenter> segmenter)
    : config_((config.Validate(), std::move(config))),
      matcher_(MakeMatcher(config_.matcher)),
      segmenter_(segmenter ? std::move(segmenter) : std::make_unique<InstanceBufferSegmenter>()),
      tracker_(config_.transform.max_fallback_age_frames),
      motion_tracker_(config_.camera_motion.max_fallback_age_frames, CameraMotion{}) {}

Synthesizer::~Synthesizer() = default;
Synthesizer::Synthesizer(Synthesizer&&) noexcept = default;
Synthesizer& Synthesizer::operator=(Synthesizer&&) noexcept = default;

void Synthesizer::Reset() {
  tracker_.Reset();
  motion_tracker_.Reset();
}

void Synthesizer::SetCamera(const MountedCamera& camera) {
  SynthesisConfig updated = config_;
  updated.camera = camera;
  updated.Validate();
  std::unique_ptr<Matcher> matcher = MakeMatcher(updated.matcher);
  config_ = std::move(updated);
  matcher_ = std::move(matcher);
  Reset();
}

SynthesisReport Synthesizer::Register(const cv::Mat& virtual_rgb, const cv::Mat& real_rgb,
                                      const std::vector<DriveAction>& actions,
                                      const cv::Mat& virtual_object_mask, const cv::Mat& virtual_depth) {
  const std::string where = "Synthesizer::Register";
  detail::RequireImage(virtual_rgb, CV_8UC3, where, "virtual_rgb");
  detail::RequireImage(real_rgb, CV_8UC3, where, "real_rgb");
  if (real_rgb.cols != config_.camera.width || real_rgb.rows != config_.camera.height) {
    throw std::invalid_argument(where + ": images are " + std::to_string(real_rgb.cols) + "x" +
                                std::to_string(real_rgb.rows) + " but the camera is " +
                                std::to_string(config_.camera.width) + "x" +
                                std::to_string(config_.camera.height));
  }
  int overscan = 0;
  try {
    overscan = OverscanOf(virtual_rgb.size(), real_rgb.size());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  const bool filter = config_.use_motion_filter && config_.matcher.kind != MatcherKind::kNone;
  if (filter && actions.empty()) {
    throw std::invalid_argument(where + ": the motion filter needs the latest actions, got none");
  }
  if (!virtual_object_mask.empty()) {
    detail::RequireImage(virtual_object_mask, CV_8UC1, where, "virtual_object_mask");
    detail::RequireSameSize(virtual_object_mask, virtual_rgb, where, "virtual_object_mask", "virtual_rgb");
  }
  if (!virtual_depth.empty()) {
    detail::RequireImage(virtual_depth, CV_32FC1, where, "virtual_depth");
    detail::RequireSameSize(virtual_depth, virtual_rgb, where, "virtual_depth", "virtual_rgb");
  }
  SynthesisReport report;
  report.matcher = ToString(config_.matcher.kind);
  report.overscan_px = overscan;
  // Crop pixels (what the matcher sees) -> the virtual image's: x + m.
  const cv::Matx33d crop_from_full(1, 0, -overscan, 0, 1, -overscan, 0, 0, 1);
  const auto t0 = Clock::now();
  if (config_.matcher.kind == MatcherKind::kNone) {
    report.transform_source = TransformSource::kNotRequested;
    report.H_real_virtual = crop_from_full;
    report.times.total_ms = MsBetween(t0, Clock::now());
    return report;
  }
  cv::Mat virtual_gray;
  cv::Mat real_gray;
  const cv::Rect crop(overscan, overscan, real_rgb.cols, real_rgb.rows);
  cv::cvtColor(virtual_rgb(crop), virtual_gray, cv::COLOR_RGB2GRAY);
  cv::cvtColor(real_rgb, real_gray, cv::COLOR_RGB2GRAY);
  // MAAF's RoI first, so that the matcher can spend its budget inside it (the paper's PT is
  // fitted to the matches in the RoI; matches elsewhere would be dropped anyway).
  const auto t_roi_start = Clock::now();
  if (filter) report.roi = ComputeMotionRoi(actions, config_.camera, config_.motion_filter);
  const auto t_roi = Clock::now();
  Correspondences matches = report.roi
                                ? matcher_->MatchInRoi(virtual_gray, real_gray, *report.roi)
                                : matcher_->Match(virtual_gray, real_gray);
  const auto t_matched = Clock::now();
  report.matches_before_filter = static_cast<int>(matches.size());
  if (config_.exclude_object_matches && !virtual_object_mask.empty()) {
    cv::Mat near_objects;  // a new buffer: the mask itself is pasted later
    if (config_.object_match_margin_px > 0) {
      const int side = 2 * config_.object_match_margin_px + 1;
      cv::dilate(virtual_object_mask(crop), near_objects,
                 cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(side, side)));
    } else {
      near_objects = virtual_object_mask(crop);
    }
    matches = DropOnObjects(matches, near_objects);
    report.matches_on_objects = report.matches_before_filter - static_cast<int>(matches.size());
  }
  if (report.roi) {
    matches = KeepInsideRoi(matches, *report.roi);
    report.motion_filter_applied = true;
  }
  report.matches_after_filter = static_cast<int>(matches.size());
  const auto t_filtered = Clock::now();
  // Matches confined to the RoI constrain a homography's perspective terms poorly.
  report.transform_model =
      report.motion_filter_applied ? config_.transform.roi_model : config_.transform.model;
  const TransformEstimate estimate = EstimatePerspectiveTransform(
      matches, real_rgb.size(), config_.transform, report.transform_model);
  const TransformTracker::Decision decision = tracker_.Update(estimate);
  report.inliers = estimate.inliers;
  report.rejection = estimate.rejection;
  report.H_real_virtual = decision.H_real_virtual * crop_from_full;
  report.transform_source = decision.source;
  if (config_.depth_warp && !virtual_depth.empty()) {
    Correspondences in_virtual_image = matches;
    for (Correspondence& m : in_virtual_image) {
      m.virtual_px.x += static_cast<float>(overscan);
      m.virtual_px.y += static_cast<float>(overscan);
    }
    const CameraMotionEstimate motion =
        EstimateCameraMotion(in_virtual_image, virtual_depth, OverscanIntrinsics(config_.camera, overscan),
                             config_.camera, config_.camera_motion);
    const auto motion_decision = motion_tracker_.Update(motion.accepted, motion.motion);
    report.motion = motion_decision.model;
    report.motion_source = motion_decision.source;
    report.motion_rejection = motion.rejection;
    report.motion_inliers = motion.inliers;
    report.depth_warp_applied =
        report.motion_source == TransformSource::kEstimated ||
        (report.motion_source == TransformSource::kPreviousTransform &&
         report.transform_source != TransformSource::kEstimated);
  }
  const auto t_fitted = Clock::now();
  report.times.match_ms = MsBetween(t0, t_roi_start) + MsBetween(t_roi, t_matched);
  report.times.filter_ms = MsBetween(t_roi_start, t_roi) + MsBetween(t_matched, t_filtered);
  report.times.transform_ms = MsBetween(t_filtered, t_fitted);
  report.times.total_ms = MsBetween(t0, t_fitted);
  return report;
}

SynthesisResult Synthesizer::Synthesize(const SynthesisInput& input) {
  const std::string where = "Synthesizer::Synthesize";
  const auto t0 = Clock::now();
  detail::RequireImage(input.virtual_instances, CV_16UC1, where, "virtual_instances");
  detail::RequireImage(input.virtual_rgb, CV_8UC3, where, "virtual_rgb");
  detail::RequireSameSize(input.virtual_instances, input.virtual_rgb, where, "virtual_instances",
                          "virtual_rgb");
  SynthesisResult result;
  // Segment first: registration leaves out the matches on the objects.
  const cv::Mat mask =
      segmenter_->Segment(input.virtual_rgb, input.virtual_instances, input.virtual_object_ids);
  const auto t_segmented = Clock::now();
  result.report = Register(input.virtual_rgb, input.real_rgb, input.actions, mask, input.virtual_depth);
  const auto t_registered = Clock::now();
  SynthesisReport& report = result.report;
  // Occlusion needs both depths; the depth warp alone only the virtual one.
  const cv::Mat occluder_depth = input.real_depth.empty() ? cv::Mat() : input.virtual_depth;
  if (!report.depth_warp_applied) {
    CompositeResult composite = Composite(input.real_rgb, input.virtual_rgb, mask, report.H_real_virtual,
                                          config_.compositor, input.real_depth, occluder_depth);
    result.ar_rgb = std::move(composite.ar_rgb);
    result.object_mask = std::move(composite.object_mask);
  } else {
    // One homography per object; painted far to near, so a nearer object covers a farther one.
    // The segmenter's mask is split by instance: its pixels on no listed object are not pasted.
    const MountedCamera virtual_camera = OverscanIntrinsics(config_.camera, report.overscan_px);
    struct Pasted {
      ObjectWarp warp;
      cv::Mat mask;
      double depth_m;
    };
    std::vector<Pasted> objects;
    std::vector<std::uint16_t> ids = input.virtual_object_ids;
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (const std::uint16_t id : ids) {
      cv::Mat object_mask = input.virtual_instances == id;
      object_mask &= mask;
      if (cv::countNonZero(object_mask) == 0) continue;
      const std::optional<cv::Matx33d> H =
          ObjectHomography(report.motion, object_mask, input.virtual_depth, virtual_camera, config_.camera);
      const double depth_m = MedianObjectDepth(object_mask, input.virtual_depth);
      objects.push_back({{id, H.value_or(report.H_real_virtual)}, std::move(object_mask), depth_m});
    }
    std::sort(objects.begin(), objects.end(),
              [](const Pasted& a, const Pasted& b) { return a.depth_m > b.depth_m; });
    result.ar_rgb = input.real_rgb.clone();
    result.object_mask = cv::Mat::zeros(input.real_rgb.size(), CV_8UC1);
    for (const Pasted& object : objects) {
      CompositeResult composite = Composite(result.ar_rgb, input.virtual_rgb, object.mask,
                                            object.warp.H_real_virtual, config_.compositor,
                                            input.real_depth, occluder_depth);
      result.ar_rgb = std::move(composite.ar_rgb);
      result.object_mask |= composite.object_mask;
      report.object_warps.push_back(object.warp);
    }
  }
  const auto t_composited = Clock::now();
  report.times.segment_ms = MsBetween(t0, t_segmented);
  report.times.composite_ms = MsBetween(t_registered, t_composited);
  report.times.total_ms = MsBetween(t0, t_composited);
  return result;
}

}  // namespace svr::synthesis
