// svr_bench_synthesis: the paper's Experiment 2 (Table I) on the shipped worlds. For sequences
// of frames along the lanes of mocam_city and agx_indoor, it renders
//   virtual: the twin with a virtual object (a vehicle or pedestrian box), from the colocated
//            pose = the true pose carried into the twin, with a colocation error (AR(1) in
//            time, a few cm and tenths of a degree),
//   real:    the physical stand-in (calibration offset, per-object errors, other appearance,
//            camera noise / blur / exposure) from the true pose, without the object,
//   truth:   the physical stand-in with the object at its true place, from the true pose,
// runs every registration method through svr::synthesis::Synthesizer and scores it against
// the truth: recognizable rate (mask IoU >= 0.5), object deviation OD from the object's
// landmarks (docs/synthesis.md defines d1 and d2), and time per frame on one core.
// Prints markdown; --write-docs rewrites "## Synthesis" of that file; --images-dir writes a
// strip of examples per world.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/cli.h"
#include "docs_section.h"
#include "svr/sim/camera.h"
#include "svr/sim/robot_sensors.h"
#include "svr/sim/scene.h"
#include "svr/metrics/object_deviation.h"
#include "svr/synthesis/synthesizer.h"
#include "svr/vehicle/bicycle.h"
#include "svr/world/perturbation.h"
#include "svr/world/road_geometry.h"
#include "svr/world/world_loader.h"

namespace {

namespace syn = svr::synthesis;
namespace world = svr::world;

constexpr const char* kSectionHeading = "## Synthesis";
constexpr svr::world::InstanceId kObjectInstance = 60000;  // above every world's ids
constexpr double kFramePeriodS = 0.1;                      // 10 Hz camera
constexpr double kEgoSpeedMps = 0.5;                       // LIMO cruise
constexpr int kMinMaskPixels = 40;                         // smaller: not a usable sample
constexpr double kRecognizableIoU = 0.5;                   // issue 7 / paper's R-rate

// Colocation error left by LIS: stationary standard deviations of an AR(1) process per axis
// (a few cm, tenths of a degree), correlation 0.9 from frame to frame.
constexpr double kSigmaXYM = 0.02;
constexpr double kSigmaZM = 0.005;
constexpr double kSigmaYawRad = 0.3 * M_PI / 180;
constexpr double kSigmaRollPitchRad = 0.15 * M_PI / 180;
constexpr double kErrorCorrelation = 0.9;

// Targets of issue 7 for NC+MAAF.
constexpr double kTargetMeanOd = 0.02;
constexpr double kTargetOdUnder5 = 0.95;
constexpr double kTargetRRate = 0.99;
constexpr double kTargetFrameMs = 33.0;

struct Method {
  std::string key;  // --methods
  std::string label;
  syn::MatcherKind kind;
  bool maaf;
  // Ablations of NC + MAAF (and NC) with one setting changed from the shipped default; they
  // have their own table, not Table I's rows.
  bool ablation = false;
  std::optional<syn::TransformModel> model;      // TransformConfig::model
  std::optional<syn::TransformModel> roi_model;  // TransformConfig::roi_model
  std::optional<double> roi_area_fraction;       // MotionFilterConfig::roi_area_fraction
  bool depth_warp = false;  // SynthesisConfig::depth_warp (the virtual depth is always given)
  bool overscan = true;    // the virtual images with the overscan margin, else their central part
};

const std::vector<Method>& AllMethods() {
  using syn::TransformModel;
  static const std::vector<Method> methods = {
      {"none", "No registration", syn::MatcherKind::kNone, false, false, std::nullopt, std::nullopt, std::nullopt},
      {"sift_bf", "SIFT + BF", syn::MatcherKind::kSiftBf, false, false, std::nullopt, std::nullopt, std::nullopt},
      {"kaze_bf", "KAZE + BF", syn::MatcherKind::kKazeBf, false, false, std::nullopt, std::nullopt, std::nullopt},
      {"ecc", "ECC (homography)", syn::MatcherKind::kEcc, false, false, std::nullopt, std::nullopt, std::nullopt},
      {"nc", "NC", syn::MatcherKind::kNc, false, false, std::nullopt, std::nullopt, std::nullopt},
      {"nc_maaf", "NC + MAAF", syn::MatcherKind::kNc, true, false, std::nullopt, std::nullopt, std::nullopt},
      {"nc_maaf_roi_homography", "NC + MAAF, homography in the RoI", syn::MatcherKind::kNc, true, true,
       std::nullopt, TransformModel::kHomography, std::nullopt},
      {"nc_maaf_area_30", "NC + MAAF, RoI 30 % of the image", syn::MatcherKind::kNc, true, true,
       std::nullopt, std::nullopt, 0.3},
      {"nc_maaf_before", "NC + MAAF, homography and RoI 30 %",
       syn::MatcherKind::kNc, true, true, std::nullopt, TransformModel::kHomography, 0.3},
      {"nc_similarity", "NC, similarity (whole image)", syn::MatcherKind::kNc, false, true,
       TransformModel::kSimilarity, std::nullopt, std::nullopt},
      {"nc_maaf_no_overscan", "NC + MAAF, virtual image without overscan (the former default)",
       syn::MatcherKind::kNc, true, true, std::nullopt, std::nullopt, std::nullopt, false, false},
      {"nc_depth_warp", "NC, depth warp (whole image)", syn::MatcherKind::kNc, false, true, std::nullopt,
       std::nullopt, std::nullopt, true},
      {"nc_maaf_depth_warp", "NC + MAAF, depth warp", syn::MatcherKind::kNc, true, true, std::nullopt,
       std::nullopt, std::nullopt, true},
  };
  return methods;
}

// The methods this run scores (--methods; all by default), in AllMethods' order. The data
// do not depend on the selection: the random draws happen before any method runs.
std::vector<Method>& SelectedMethods() {
  static std::vector<Method> methods = AllMethods();
  return methods;
}
const std::vector<Method>& Methods() { return SelectedMethods(); }

// Index of the method with @p key in Methods(), or -1 when it is not selected.
int MethodIndex(const std::string& key) {
  for (std::size_t m = 0; m < Methods().size(); ++m) {
    if (Methods()[m].key == key) return static_cast<int>(m);
  }
  return -1;
}

struct FrameScore {
  bool recognizable = false;
  double iou = 0;
  double od = 0;
  bool od_valid = false;
  double ms = 0;
  syn::StageTimes times;
  syn::TransformSource source = syn::TransformSource::kNotRequested;
  int inliers = 0;
  bool pedestrian = false;
  syn::TransformRejection rejection = syn::TransformRejection::kAccepted;
  int matches_after_filter = 0;
  bool depth_warp_applied = false;
  syn::TransformSource motion_source = syn::TransformSource::kNotRequested;
  int motion_inliers = 0;
};

// Per frame, what bounds the R-rate independently of any method (docs/synthesis.md):
// true_pose_iou: the twin rendered from the true pose (no colocation error, no registration)
// against the ground truth, i.e. do the twin's and the physical world's object coincide;
// oracle_iou: the virtual mask warped by the homography fitted to the object's own landmarks
// (v_k -> g_k, least squares), the best a single homography can do for this object.
struct FrameBound {
  double true_pose_iou = 0;
  double oracle_iou = 0;
  bool oracle_valid = false;
  double oracle_motion_iou = 0;  // warped by the true camera motion and the virtual depth
  bool pedestrian = false;
};

struct ObjectSpec {
  Eigen::Vector3d size;
  std::string material;
};

Eigen::Isometry3d PlanarPose(double x, double y, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, 0);
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

double IoU(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat both;
  cv::Mat either;
  cv::bitwise_and(a, b, both);
  cv::bitwise_or(a, b, either);
  const int u = cv::countNonZero(either);
  return u == 0 ? 0.0 : static_cast<double>(cv::countNonZero(both)) / u;
}

std::string Percent(double v, int digits = 1) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << 100.0 * v << " %";
  return out.str();
}

std::string Fixed(double v, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

cv::Mat Labelled(const cv::Mat& rgb, const std::string& label) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::rectangle(bgr, cv::Rect(0, 0, bgr.cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(bgr, label, cv::Point(4, 13), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  return bgr;
}

struct WorldRun {
  std::string name;
  int frames = 0;
  int skipped = 0;
  std::vector<std::vector<FrameScore>> scores;  // [method][frame]
  std::vector<FrameBound> bounds;               // [frame]
};

class WorldBench {
 public:
  WorldBench(const std::string& worlds_dir, const std::string& name, int overscan_px)
      : name_(name),
        twin_(world::LoadWorld(worlds_dir + "/" + name + ".yaml")),
        physical_(world::LoadPhysicalWorld(worlds_dir + "/" + name + ".yaml",
                                           worlds_dir + "/" + name + ".physical.yaml")),
        twin_scene_(twin_),
        physical_scene_(physical_) {
    svr::sim::CameraConfig config = svr::sim::RobotCamera();
    config.threads = 1;
    camera_ = std::make_unique<svr::sim::CameraModel>(config);
    static_cast<svr::geometry::CameraIntrinsics&>(intrinsics_) = config;
    intrinsics_.X_base_camera = config.X_base_camera;
    overscan_px_ = overscan_px;
    virtual_intrinsics_ = syn::OverscanIntrinsics(intrinsics_, overscan_px);
    virtual_camera_ = std::make_unique<svr::sim::CameraModel>(svr::sim::WithOverscan(config, overscan_px));
    for (const world::Road& road : twin_.roads) {
      for (int lane = 0; lane < road.lanes; ++lane) {
        world::LanePath path = world::LaneTravelPath(road, lane);
        if (path.closed() || path.Length() > 4.0) lanes_.push_back({road.lane_width_m, std::move(path)});
      }
    }
  }

  // One synthesizer per method, configured as the method says.
  std::vector<syn::Synthesizer> MakeSynthesizers(const syn::MotionFilterConfig& motion_filter) const {
    std::vector<syn::Synthesizer> synthesizers;
    for (const Method& m : Methods()) {
      syn::SynthesisConfig config;
      config.matcher.kind = m.kind;
      config.use_motion_filter = m.maaf;
      config.motion_filter = motion_filter;
      if (m.roi_area_fraction) config.motion_filter.roi_area_fraction = *m.roi_area_fraction;
      if (m.model) config.transform.model = *m.model;
      if (m.roi_model) config.transform.roi_model = *m.roi_model;
      config.depth_warp = m.depth_warp;
      config.camera = intrinsics_;
      synthesizers.emplace_back(config);
    }
    return synthesizers;
  }

  // What bounds the R-rate on this frame: the twin rendered from the true pose, the best one
  // homography (fitted to the object's own corners) and the true camera motion's warp.
  FrameBound OracleBounds(bool pedestrian, const svr::sim::CameraFrame& true_pose_frame,
                          const svr::sim::CameraFrame& real_frame, const svr::sim::CameraFrame& virtual_frame,
                          const cv::Mat& truth_mask, const cv::Mat& virtual_mask,
                          const std::vector<Eigen::Vector2d>& virtual_landmarks,
                          const std::vector<Eigen::Vector2d>& truth_landmarks, const Eigen::Isometry3d& X_P_base,
                          const Eigen::Isometry3d& X_V_base_colocated) const {
    FrameBound bound;
    bound.pedestrian = pedestrian;
    bound.true_pose_iou = IoU(true_pose_frame.instances == kObjectInstance, truth_mask);
    if (virtual_landmarks.size() >= 4) {
      std::vector<cv::Point2f> from;
      std::vector<cv::Point2f> to;
      for (std::size_t k = 0; k < virtual_landmarks.size(); ++k) {
        from.emplace_back(cv::Point2f(static_cast<float>(virtual_landmarks[k].x()),
                                      static_cast<float>(virtual_landmarks[k].y())));
        to.emplace_back(cv::Point2f(static_cast<float>(truth_landmarks[k].x()),
                                    static_cast<float>(truth_landmarks[k].y())));
      }
      const cv::Mat H = cv::findHomography(from, to, 0);
      if (!H.empty()) {
        const syn::CompositeResult oracle =
            syn::Composite(real_frame.rgb, virtual_frame.rgb, virtual_mask, cv::Matx33d(H),
                           syn::CompositorConfig{}, real_frame.depth, virtual_frame.depth);
        bound.oracle_iou = IoU(oracle.object_mask, truth_mask);
        bound.oracle_valid = true;
      }
    }
    {
      // x_realcam = X_realcam_virtualcam x_virtualcam for the object's points.
      const Eigen::Isometry3d X_real_virtual = (X_P_base * intrinsics_.X_base_camera).inverse() *
                                               physical_.X_physical_virtual *
                                               (X_V_base_colocated * intrinsics_.X_base_camera);
      syn::CameraMotion motion;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) motion.R_real_virtual(r, c) = X_real_virtual.linear()(r, c);
        motion.t_real_virtual[r] = X_real_virtual.translation()[r];
      }
      const std::optional<cv::Matx33d> H =
          syn::ObjectHomography(motion, virtual_mask, virtual_frame.depth, virtual_intrinsics_, intrinsics_);
      if (H) {
        const syn::CompositeResult oracle =
            syn::Composite(real_frame.rgb, virtual_frame.rgb, virtual_mask, *H, syn::CompositorConfig{},
                           real_frame.depth, virtual_frame.depth);
        bound.oracle_motion_iou = IoU(oracle.object_mask, truth_mask);
      }
    }
    return bound;
  }

  // One method's score on one frame: IoU with the truth, timing and transform report, and the
  // OD of the object's own warp (the landmarks are in the overscan image's pixels).
  FrameScore ScoreFrame(const Method& method, const syn::SynthesisResult& result, const cv::Mat& truth_mask,
                        bool pedestrian, const std::vector<Eigen::Vector2d>& virtual_landmarks,
                        const std::vector<Eigen::Vector2d>& truth_landmarks, const cv::Size& image_size) const {
    FrameScore score;
    score.iou = IoU(result.object_mask, truth_mask);
    score.recognizable = score.iou >= kRecognizableIoU;
    score.ms = result.report.times.total_ms;
    score.times = result.report.times;
    score.source = result.report.transform_source;
    score.inliers = result.report.inliers;
    score.pedestrian = pedestrian;
    score.rejection = result.report.rejection;
    score.matches_after_filter = result.report.matches_after_filter;
    score.depth_warp_applied = result.report.depth_warp_applied;
    score.motion_source = result.report.motion_source;
    score.motion_inliers = result.report.motion_inliers;
    if (virtual_landmarks.size() >= 4) {
      // The object's own warp; the landmarks are in the overscan image's pixels.
      cv::Matx33d H = result.report.H_real_virtual;
      for (const syn::ObjectWarp& w : result.report.object_warps) {
        if (w.instance_id == kObjectInstance) H = w.H_real_virtual;
      }
      if (!method.overscan) {
        H = H * cv::Matx33d(1, 0, -overscan_px_, 0, 1, -overscan_px_, 0, 0, 1);
      }
      std::vector<Eigen::Vector2d> synthesized;
      for (const Eigen::Vector2d& v : virtual_landmarks) {
        const cv::Vec3d q = H * cv::Vec3d(v.x(), v.y(), 1);
        synthesized.emplace_back(q[0] / q[2], q[1] / q[2]);
      }
      score.od = svr::metrics::ObjectDeviation(truth_landmarks, synthesized, image_size.width, image_size.height);
      score.od_valid = true;
    }
    return score;
  }

  // The example strip of docs/images: virtual, real, each method's AR image, the truth, in
  // rows of four panels. @throws std::runtime_error if it cannot be written.
  void WriteStrip(const std::string& images_dir, const cv::Mat& virtual_rgb, const cv::Mat& real_rgb,
                  const std::vector<cv::Mat>& composites, const cv::Mat& truth_rgb) const {
    std::vector<cv::Mat> panels = {Labelled(virtual_rgb, "virtual"), Labelled(real_rgb, "real")};
    panels.insert(panels.end(), composites.begin(), composites.end());
    panels.push_back(Labelled(truth_rgb, "ground truth"));
    // Rows of four panels, the last one padded with black.
    std::vector<cv::Mat> rows;
    for (std::size_t i = 0; i < panels.size(); i += 4) {
      std::vector<cv::Mat> row(panels.begin() + static_cast<long>(i),
                               panels.begin() + static_cast<long>(std::min(panels.size(), i + 4)));
      while (row.size() < 4) row.push_back(cv::Mat::zeros(panels[0].size(), panels[0].type()));
      cv::Mat joined;
      cv::hconcat(row, joined);
      rows.push_back(joined);
    }
    cv::Mat strip;
    cv::vconcat(rows, strip);
    const std::string path = images_dir + "/synthesis_" + name_ + "_strip.png";
    if (!cv::imwrite(path, strip)) throw std::runtime_error("cannot write " + path);
  }

  WorldRun Run(int sequences, int frames_per_sequence, std::mt19937_64& rng, const std::string& images_dir,
               const syn::MotionFilterConfig& motion_filter) {
    WorldRun run;
    run.name = name_;
    run.scores.resize(Methods().size());
    std::vector<syn::Synthesizer> synthesizers = MakeSynthesizers(motion_filter);
    const svr::vehicle::VehicleParams vehicle;
    std::uniform_real_distribution<double> unit(0, 1);
    std::normal_distribution<double> normal(0, 1);
    std::uint64_t frame_index = 0;
    bool strip_written = images_dir.empty();
    for (int sequence = 0; sequence < sequences; ++sequence) {
      for (auto& s : synthesizers) s.Reset();
      const Lane& lane = lanes_[static_cast<std::size_t>(unit(rng) * static_cast<double>(lanes_.size())) % lanes_.size()];
      const double travel_m = kEgoSpeedMps * kFramePeriodS * frames_per_sequence;
      const double s_start = unit(rng) * std::max(0.0, lane.path.Length() - (lane.path.closed() ? 0.0 : travel_m + 3.0));
      // The object: a vehicle (70 %) or pedestrian, 1.6-2.4 m ahead of the rear axle, on the
      // ego's lane (70 %) or beside it by one lane width, turned a little off the lane.
      const bool vehicle_object = unit(rng) < 0.7;
      const ObjectSpec object = vehicle_object ? ObjectSpec{{0.32, 0.22, 0.25}, "agent_vehicle"}
                                               : ObjectSpec{{0.08, 0.08, 0.22}, "agent_pedestrian"};
      const double s_object = s_start + 1.6 + 0.8 * unit(rng);
      const double lateral = unit(rng) < 0.7 ? 0.0 : (unit(rng) < 0.5 ? -1 : 1) * lane.width_m;
      const Eigen::Vector2d on_lane = lane.path.PointAt(s_object);
      const double heading = lane.path.HeadingAt(s_object);
      const Eigen::Isometry3d X_V_object =
          PlanarPose(on_lane.x() - std::sin(heading) * lateral, on_lane.y() + std::cos(heading) * lateral,
                     heading + 0.2 * (2 * unit(rng) - 1));
      const Eigen::Isometry3d X_P_object = physical_.X_physical_virtual * X_V_object;
      auto twin_agent = twin_scene_.AddAgent(object.size, twin_.MaterialNamed(object.material), kObjectInstance);
      auto physical_agent =
          physical_scene_.AddAgent(object.size, physical_.MaterialNamed(object.material), kObjectInstance);
      twin_scene_.SetAgentPose(twin_agent, X_V_object);
      physical_scene_.SetAgentPose(physical_agent, X_P_object);
      Eigen::Matrix<double, 6, 1> error = Eigen::Matrix<double, 6, 1>::Zero();
      const Eigen::Matrix<double, 6, 1> sigma =
          (Eigen::Matrix<double, 6, 1>() << kSigmaXYM, kSigmaXYM, kSigmaZM, kSigmaRollPitchRad, kSigmaRollPitchRad,
           kSigmaYawRad).finished();
      for (int i = 0; i < 6; ++i) error[i] = sigma[i] * normal(rng);
      for (int frame = 0; frame < frames_per_sequence; ++frame, ++frame_index) {
        if (frame > 0) {
          for (int i = 0; i < 6; ++i) {
            error[i] = kErrorCorrelation * error[i] +
                       std::sqrt(1 - kErrorCorrelation * kErrorCorrelation) * sigma[i] * normal(rng);
          }
        }
        const double s = s_start + kEgoSpeedMps * kFramePeriodS * frame;
        const Eigen::Vector2d p = lane.path.PointAt(s);
        const double yaw = lane.path.HeadingAt(s);
        const Eigen::Isometry3d X_V_base = PlanarPose(p.x(), p.y(), yaw);  // the twin's lane
        const Eigen::Isometry3d X_P_base = physical_.X_physical_virtual * X_V_base;  // truth
        Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
        E.translation() = error.head<3>();
        E.linear() = (Eigen::AngleAxisd(error[5], Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(error[4], Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(error[3], Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
        const Eigen::Isometry3d X_V_base_colocated = X_V_base * E;
        // The steer the lane asks for here (curvature over +-10 cm), as the driver's action.
        const double curvature = WrapAngle(lane.path.HeadingAt(s + 0.1) - lane.path.HeadingAt(s - 0.1)) / 0.2;
        const double steer = std::atan(vehicle.wheelbase_m * curvature);

        // The virtual world renders with an overscan margin; its central part is the image of
        // the real camera's intrinsics (for the methods without overscan).
        const svr::sim::CameraFrame virtual_frame =
            virtual_camera_->Render(twin_scene_, X_V_base_colocated, frame_index);
        const cv::Rect central(overscan_px_, overscan_px_, intrinsics_.width, intrinsics_.height);
        physical_scene_.SetAgentVisible(physical_agent, false);
        const svr::sim::CameraFrame real_frame = camera_->Render(physical_scene_, X_P_base, frame_index);
        physical_scene_.SetAgentVisible(physical_agent, true);
        const svr::sim::CameraFrame truth_frame = camera_->Render(physical_scene_, X_P_base, frame_index);
        const cv::Mat truth_mask = truth_frame.instances == kObjectInstance;
        const cv::Mat virtual_mask = virtual_frame.instances == kObjectInstance;  // with overscan
        const svr::sim::CameraFrame true_pose_frame = camera_->Render(twin_scene_, X_V_base, frame_index);
        if (cv::countNonZero(truth_mask) < kMinMaskPixels ||
            cv::countNonZero(virtual_mask(central)) < kMinMaskPixels) {
          ++run.skipped;
          continue;
        }
        // Landmarks: box corners in front of both cameras.
        const Eigen::Isometry3d X_virtualcam_object =
            (X_V_base_colocated * intrinsics_.X_base_camera).inverse() * X_V_object;
        const Eigen::Isometry3d X_realcam_object = (X_P_base * intrinsics_.X_base_camera).inverse() * X_P_object;
        std::vector<Eigen::Vector2d> virtual_landmarks;
        std::vector<Eigen::Vector2d> truth_landmarks;
        // The agent's frame A is the centre of its bottom face.
        for (const Eigen::Vector3d& corner : svr::metrics::BoxCorners(object.size, 0.0)) {
          const auto v = virtual_intrinsics_.Project(X_virtualcam_object * corner);
          const auto g = intrinsics_.Project(X_realcam_object * corner);
          if (v && g) {
            virtual_landmarks.emplace_back(v->x, v->y);
            truth_landmarks.emplace_back(g->x, g->y);
          }
        }
        syn::SynthesisInput input;
        input.real_rgb = real_frame.rgb;
        input.virtual_rgb = virtual_frame.rgb;
        input.virtual_instances = virtual_frame.instances;
        input.virtual_object_ids = {kObjectInstance};
        input.real_depth = real_frame.depth;
        input.virtual_depth = virtual_frame.depth;
        input.actions = {{kEgoSpeedMps, steer}};
        syn::SynthesisInput central_input = input;
        central_input.virtual_rgb = virtual_frame.rgb(central);
        central_input.virtual_instances = virtual_frame.instances(central);
        central_input.virtual_depth = virtual_frame.depth(central);
        const FrameBound bound = OracleBounds(!vehicle_object, true_pose_frame, real_frame, virtual_frame, truth_mask,
                                              virtual_mask, virtual_landmarks, truth_landmarks, X_P_base,
                                              X_V_base_colocated);
        run.bounds.push_back(bound);
        std::vector<cv::Mat> composites;
        for (std::size_t m = 0; m < Methods().size(); ++m) {
          const syn::SynthesisResult result =
              synthesizers[m].Synthesize(Methods()[m].overscan ? input : central_input);
          const FrameScore score = ScoreFrame(Methods()[m], result, truth_mask, !vehicle_object, virtual_landmarks,
                                              truth_landmarks, real_frame.rgb.size());
          run.scores[m].push_back(score);
          if (!strip_written && !Methods()[m].ablation) {
            composites.push_back(Labelled(result.ar_rgb, Methods()[m].label));
          }
        }
        ++run.frames;
        if (!strip_written && frame == frames_per_sequence / 2) {
          WriteStrip(images_dir, virtual_frame.rgb(central).clone(), real_frame.rgb, composites, truth_frame.rgb);
          strip_written = true;
        }
      }
      // Agents cannot be removed; hide this sequence's object for good.
      twin_scene_.SetAgentVisible(twin_agent, false);
      physical_scene_.SetAgentVisible(physical_agent, false);
    }
    return run;
  }

 private:
  struct Lane {
    double width_m;
    world::LanePath path;
  };
  std::string name_;
  world::World twin_;
  world::World physical_;
  svr::sim::Scene twin_scene_;
  svr::sim::Scene physical_scene_;
  std::unique_ptr<svr::sim::CameraModel> camera_;
  std::unique_ptr<svr::sim::CameraModel> virtual_camera_;  // with the overscan margin
  syn::MountedCamera intrinsics_;
  syn::MountedCamera virtual_intrinsics_;
  int overscan_px_ = 0;
  std::vector<Lane> lanes_;
};

struct Summary {
  int frames = 0;
  double r_rate = 0;
  double mean_od = 0;
  double od_under_5 = 0;
  double od_over_10 = 0;
  double estimated = 0;
  double previous = 0;
  double identity = 0;
  double median_ms = 0;
  double p99_ms = 0;
};

Summary Summarise(const std::vector<FrameScore>& scores) {
  Summary s;
  s.frames = static_cast<int>(scores.size());
  std::vector<double> ms;
  int od_frames = 0;
  for (const FrameScore& f : scores) {
    s.r_rate += f.recognizable;
    ms.push_back(f.ms);
    s.estimated += f.source == syn::TransformSource::kEstimated;
    s.previous += f.source == syn::TransformSource::kPreviousTransform;
    s.identity += f.source == syn::TransformSource::kIdentity;
    if (!f.od_valid) continue;
    ++od_frames;
    s.mean_od += f.od;
    s.od_under_5 += f.od < 0.05;
    s.od_over_10 += f.od > 0.10;
  }
  const double n = std::max(1, s.frames);
  const double nod = std::max(1, od_frames);
  s.r_rate /= n;
  s.estimated /= n;
  s.previous /= n;
  s.identity /= n;
  s.mean_od /= nod;
  s.od_under_5 /= nod;
  s.od_over_10 /= nod;
  s.median_ms = Quantile(ms, 0.5);
  s.p99_ms = Quantile(ms, 0.99);
  return s;
}

// What the report says about how the frames were made.
struct ReportSettings {
  int sequences = 0;
  int frames = 0;
  int overscan_px = 0;
  syn::MotionFilterConfig motion_filter;
  std::string command;
};

// One row per frame and method (--frames-csv). @throws std::runtime_error if it cannot write.
void WriteFramesCsv(const std::string& path, const std::vector<WorldRun>& runs) {
  std::ofstream csv(path);
  if (!csv) throw std::runtime_error("cannot write " + path);
  csv << "world,frame,method,object,od_valid,od,iou,source,rejection,inliers,correspondences,depth_warp,motion_source,motion_inliers,ms,match_ms,filter_ms,transform_ms,segment_ms,composite_ms\n";
  for (const WorldRun& run : runs) {
    for (std::size_t m = 0; m < Methods().size(); ++m) {
      for (std::size_t i = 0; i < run.scores[m].size(); ++i) {
        const FrameScore& f = run.scores[m][i];
        csv << run.name << "," << i << "," << Methods()[m].key << ","
            << (f.pedestrian ? "pedestrian" : "vehicle") << "," << f.od_valid << "," << f.od << ","
            << f.iou << "," << syn::ToString(f.source) << "," << syn::ToString(f.rejection) << ","
            << f.inliers << "," << f.matches_after_filter << "," << f.depth_warp_applied << ","
            << syn::ToString(f.motion_source) << "," << f.motion_inliers << "," << f.ms << "," << f.times.match_ms << ","
            << f.times.filter_ms << "," << f.times.transform_ms << "," << f.times.segment_ms << ","
            << f.times.composite_ms << "\n";
      }
    }
  }
}

// The "## Synthesis" section: Table I, the ablations, per world, the R-rate bounds, the
// rejection reasons, the depth warp, MAAF's split and the targets.
// Per world: R-rate / mean OD of each method.
void AppendPerWorld(std::ostringstream& out, const std::vector<WorldRun>& runs) {
  out << "\nPer world (R-rate / mean OD):\n\n| method |";
  for (const WorldRun& run : runs) out << " " << run.name << " |";
  out << "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
  out << "\n";
  for (std::size_t m = 0; m < Methods().size(); ++m) {
    if (Methods()[m].ablation) continue;
    out << "| " << Methods()[m].label << " |";
    for (const WorldRun& run : runs) {
      const Summary s = Summarise(run.scores[m]);
      out << " " << Percent(s.r_rate) << " / " << Percent(s.mean_od, 2) << " |";
    }
    out << "\n";
  }
}

// R-rate by object kind, and what bounds it (FrameBound).
void AppendBounds(std::ostringstream& out, const std::vector<std::vector<FrameScore>>& all,
                  const std::vector<FrameBound>& bounds) {
  const auto share = [&](auto&& selected, auto&& good) {
    int n = 0;
    int k = 0;
    for (std::size_t i = 0; i < bounds.size(); ++i) {
      if (!selected(i)) continue;
      ++n;
      k += good(i);
    }
    return n == 0 ? std::string("–") : Percent(static_cast<double>(k) / n);
  };
  const auto all_kinds = [](std::size_t) { return true; };
  const auto vehicles = [&](std::size_t i) { return !bounds[i].pedestrian; };
  const auto pedestrians = [&](std::size_t i) { return bounds[i].pedestrian; };
  int pedestrian_frames = 0;
  for (const FrameBound& b : bounds) pedestrian_frames += b.pedestrian;
  out << "\nR-rate by object, and what bounds it: *twin from the true pose* is the virtual "
      << "object rendered without colocation error or registration (do the twin's and the "
      << "physical world's object coincide); *oracle homography* warps the virtual mask (with its "
      << "overscan) by the homography fitted to the object's own 8 corners (v_k -> g_k), the best one "
      << "homography can do for the object; *oracle camera motion* by the homography the true camera "
      << "motion and the object's virtual depth induce (the depth warp with a perfect motion):\n\n"
      << "| | all (" << bounds.size() << ") | vehicles (" << bounds.size() - pedestrian_frames
      << ") | pedestrians (" << pedestrian_frames << ") |\n|---|---|---|---|\n";
  const auto bound_row = [&](const std::string& label, auto&& good) {
    out << "| " << label << " | " << share(all_kinds, good) << " | " << share(vehicles, good) << " | "
        << share(pedestrians, good) << " |\n";
  };
  bound_row("twin from the true pose", [&](std::size_t i) { return bounds[i].true_pose_iou >= kRecognizableIoU; });
  bound_row("oracle homography",
            [&](std::size_t i) { return bounds[i].oracle_valid && bounds[i].oracle_iou >= kRecognizableIoU; });
  bound_row("oracle camera motion", [&](std::size_t i) { return bounds[i].oracle_motion_iou >= kRecognizableIoU; });
  for (std::size_t m = 0; m < Methods().size(); ++m) {
    if (Methods()[m].ablation) continue;
    bound_row(Methods()[m].label, [&](std::size_t i) { return all[m][i].recognizable; });
  }
}

// Why estimates were rejected (the fallbacks), per method.
void AppendRejections(std::ostringstream& out, const std::vector<std::vector<FrameScore>>& all) {
  const std::vector<syn::TransformRejection> reasons = {
      syn::TransformRejection::kTooFewMatches, syn::TransformRejection::kEstimationFailed,
      syn::TransformRejection::kTooFewInliers, syn::TransformRejection::kIllConditioned,
      syn::TransformRejection::kExcessiveDistortion};
  out << "\nWhy a frame's estimate was rejected (share of frames), and the median number of "
      << "correspondences the robust fit got:\n\n| method |";
  for (syn::TransformRejection r : reasons) out << " " << syn::ToString(r) << " |";
  out << " median correspondences |\n|---|";
  for (std::size_t i = 0; i <= reasons.size(); ++i) out << "---|";
  out << "\n";
  for (std::size_t m = 0; m < Methods().size(); ++m) {
    if (Methods()[m].kind == syn::MatcherKind::kNone) continue;
    out << "| " << Methods()[m].label << " |";
    std::vector<double> counts;
    for (syn::TransformRejection r : reasons) {
      int k = 0;
      for (const FrameScore& f : all[m]) k += f.rejection == r;
      out << " " << Percent(static_cast<double>(k) / std::max<std::size_t>(1, all[m].size())) << " |";
    }
    for (const FrameScore& f : all[m]) counts.push_back(f.matches_after_filter);
    out << " " << Fixed(Quantile(counts, 0.5), 0) << " |\n";
  }
}

// The depth warp: how often the camera motion was there to warp the objects with.
void AppendDepthWarp(std::ostringstream& out, const std::vector<std::vector<FrameScore>>& all) {
  bool any_depth_warp = false;
  for (const Method& m : Methods()) any_depth_warp = any_depth_warp || m.depth_warp;
  if (any_depth_warp) {
    out << "\nDepth warp: share of frames whose object was warped by the camera motion (this frame's, or "
        << "the previous one while the transform is not this frame's either), where the motion came "
        << "from, and the median number of PnP inliers:\n\n"
        << "| method | warped by the motion | motion: estimated / previous / identity | median inliers |\n"
        << "|---|---|---|---|\n";
    for (std::size_t m = 0; m < Methods().size(); ++m) {
      if (!Methods()[m].depth_warp) continue;
      const double n = static_cast<double>(std::max<std::size_t>(1, all[m].size()));
      int warped = 0;
      int counts[3] = {0, 0, 0};
      std::vector<double> inliers;
      for (const FrameScore& f : all[m]) {
        warped += f.depth_warp_applied;
        counts[0] += f.motion_source == syn::TransformSource::kEstimated;
        counts[1] += f.motion_source == syn::TransformSource::kPreviousTransform;
        counts[2] += f.motion_source == syn::TransformSource::kIdentity;
        inliers.push_back(f.motion_inliers);
      }
      out << "| " << Methods()[m].label << " | " << Percent(warped / n) << " | " << Percent(counts[0] / n, 0)
          << " / " << Percent(counts[1] / n, 0) << " / " << Percent(counts[2] / n, 0) << " | "
          << Fixed(Quantile(inliers, 0.5), 0) << " |\n";
    }
  }
}

// Is MAAF's region worse or better where it gives its own estimate? NC + MAAF against NC on
// the frames where NC + MAAF's estimate was accepted, and on the others.
void AppendMaafSplit(std::ostringstream& out, const std::vector<std::vector<FrameScore>>& all) {
  if (MethodIndex("nc") >= 0 && MethodIndex("nc_maaf") >= 0) {
    const auto nc = static_cast<std::size_t>(MethodIndex("nc"));
    const auto maaf = static_cast<std::size_t>(MethodIndex("nc_maaf"));
    double od_maaf[2] = {0, 0};
    double od_nc[2] = {0, 0};
    int n[2] = {0, 0};
    for (std::size_t i = 0; i < all[maaf].size(); ++i) {
      if (!all[maaf][i].od_valid) continue;
      const int k = all[maaf][i].source == syn::TransformSource::kEstimated ? 0 : 1;
      od_maaf[k] += all[maaf][i].od;
      od_nc[k] += all[nc][i].od;
      ++n[k];
    }
    out << "\nMean OD of NC + MAAF and of NC on the same frames, split by whether NC + MAAF's "
        << "own estimate was accepted:\n\n| frames | count | NC + MAAF | NC |\n|---|---|---|---|\n";
    const char* labels[2] = {"NC + MAAF estimated", "NC + MAAF fell back"};
    for (int k = 0; k < 2; ++k) {
      out << "| " << labels[k] << " | " << n[k] << " | " << Percent(od_maaf[k] / std::max(1, n[k]), 2) << " | "
          << Percent(od_nc[k] / std::max(1, n[k]), 2) << " |\n";
    }
  }
}

// The targets for NC + MAAF, met or not.
void AppendTargets(std::ostringstream& out, const std::vector<Summary>& summaries) {
  const auto verdict = [](bool ok) { return ok ? "met" : "NOT met"; };
  if (MethodIndex("nc_maaf") >= 0) {
    const Summary& ours = summaries[static_cast<std::size_t>(MethodIndex("nc_maaf"))];
    out << "\nTargets for NC + MAAF (issue 7): mean OD <= " << Percent(kTargetMeanOd, 0) << ": "
        << verdict(ours.mean_od <= kTargetMeanOd) << "; OD < 5 % in >= " << Percent(kTargetOdUnder5, 0)
        << ": " << verdict(ours.od_under_5 >= kTargetOdUnder5) << "; R-rate >= " << Percent(kTargetRRate, 0)
        << ": " << verdict(ours.r_rate >= kTargetRRate) << "; <= " << kTargetFrameMs << " ms per frame (p99): "
        << verdict(ours.p99_ms <= kTargetFrameMs) << ".\n";
  }
}

std::string TableISection(const std::vector<WorldRun>& runs, const std::vector<std::vector<FrameScore>>& all,
                          const std::vector<FrameBound>& bounds, int total_frames, const ReportSettings& settings) {
  const int sequences = settings.sequences;
  const int frames = settings.frames;
  const int overscan_px = settings.overscan_px;
  const syn::MotionFilterConfig& motion_filter = settings.motion_filter;
  const std::string& command = settings.command;
  std::ostringstream out;
  out << kSectionHeading << "\n\n"
      << "The paper's Table I (Experiment 2) on the shipped worlds, " << total_frames
      << " real/virtual pairs (" << runs[0].frames << " mocam_city, " << runs[1].frames
      << " agx_indoor; " << sequences << " sequences of " << frames
      << " frames per world at 10 Hz, 0.5 m/s), 320 x 240, colocation error AR(1) with sigma "
      << kSigmaXYM * 100 << " cm (x, y), " << kSigmaZM * 100 << " cm (z), "
      << kSigmaYawRad * 180 / M_PI << " deg (yaw), " << kSigmaRollPitchRad * 180 / M_PI
      << " deg (roll, pitch); MAAF looks at least " << motion_filter.min_lookahead_m
      << " m ahead, its RoI covers " << Percent(motion_filter.roi_area_fraction, 0)
      << " of the image and the matches in it are fitted with a similarity; the virtual image is rendered with an overscan of "
      << overscan_px << " px on every side (docs/synthesis.md). Definitions of R-rate and OD (d1, d2): docs/synthesis.md. "
      << "Time: the whole Synthesizer::Synthesize per frame (registration, segmentation, "
      << "compositing) on one core (cv::setNumThreads(1)).\n\n"
      << "```\n" << command << "\n```\n\n"
      << "| method | R-rate | mean OD | OD < 5 % | OD > 10 % | transform: estimated / previous / identity | median ms | p99 ms |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  std::vector<Summary> summaries;
  for (std::size_t m = 0; m < Methods().size(); ++m) summaries.push_back(Summarise(all[m]));
  const auto table_row = [&](std::size_t m) {
    const Summary& s = summaries[m];
    const bool none = Methods()[m].kind == syn::MatcherKind::kNone;
    out << "| " << Methods()[m].label << " | " << Percent(s.r_rate) << " | " << Percent(s.mean_od, 2) << " | "
        << Percent(s.od_under_5) << " | " << Percent(s.od_over_10) << " | "
        << (none ? std::string("(none requested)")
                 : Percent(s.estimated, 0) + " / " + Percent(s.previous, 0) + " / " + Percent(s.identity, 0))
        << " | " << Fixed(s.median_ms, 2) << " | " << Fixed(s.p99_ms, 2) << " |\n";
  };
  for (std::size_t m = 0; m < Methods().size(); ++m) {
    if (!Methods()[m].ablation) table_row(m);
  }
  bool any_ablation = false;
  for (const Method& m : Methods()) any_ablation = any_ablation || m.ablation;
  if (any_ablation) {
    out << "\nAblations of NC + MAAF (one setting changed from the shipped one: RoI "
        << Percent(motion_filter.roi_area_fraction, 0) << " of the image, a similarity fitted to the "
        << "matches in the RoI, a homography to the whole image's, overscan " << overscan_px
        << " px, one transform for the image; *depth warp*: each object warped by the camera motion "
        << "and its own depth), on the same frames:\n\n"
        << "| method | R-rate | mean OD | OD < 5 % | OD > 10 % | transform: estimated / previous / identity | median ms | p99 ms |\n"
        << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t m = 0; m < Methods().size(); ++m) {
      if (Methods()[m].ablation || Methods()[m].key == "nc" || Methods()[m].key == "nc_maaf") table_row(m);
    }
  }
  AppendPerWorld(out, runs);
  AppendBounds(out, all, bounds);
  AppendRejections(out, all);
  AppendDepthWarp(out, all);
  AppendMaafSplit(out, all);
  AppendTargets(out, summaries);
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_synthesis: the paper's Table I (DVSN) on the shipped worlds"};
  std::string worlds_dir = std::string(SVR_SOURCE_DIR) + "/deploy/worlds";
  std::string docs;
  std::string images_dir;
  int sequences = 8;
  int frames = 20;
  unsigned seed = 1;
  app.add_option("--worlds-dir", worlds_dir, "directory of the deployed world files");
  app.add_option("--sequences", sequences, "sequences per world")->check(CLI::PositiveNumber);
  app.add_option("--frames", frames, "frames per sequence (10 Hz, 0.5 m/s)")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "random seed of lanes, objects and colocation errors");
  app.add_option("--write-docs", docs, "replace the '## Synthesis' section of this file");
  app.add_option("--images-dir", images_dir, "write docs/images-style example strips here");
  int overscan_px = 32;
  app.add_option("--overscan-px", overscan_px, "margin of the virtual render on every side (default 32)")
      ->check(CLI::Range(0, 128));
  // MAAF's own parameter (the paper: the horizon "can be finetuned"), for sensitivity runs;
  // Table I in the docs uses the default.
  syn::MotionFilterConfig motion_filter;
  app.add_option("--maaf-min-lookahead-m", motion_filter.min_lookahead_m,
                 "MotionFilterConfig::min_lookahead_m (default 1 m)")
      ->check(CLI::PositiveNumber);
  app.add_option("--maaf-roi-area-fraction", motion_filter.roi_area_fraction,
                 "MotionFilterConfig::roi_area_fraction (default 0.45)")
      ->check(CLI::Range(0.01, 1.0));
  std::vector<std::string> method_keys;
  std::vector<std::string> known_keys;
  for (const Method& m : AllMethods()) known_keys.push_back(m.key);
  app.add_option("--methods", method_keys,
                 "score only these methods on the same frames (none, sift_bf, kaze_bf, ecc, nc, nc_maaf "
                 "and the ablations nc_maaf_roi_homography, nc_maaf_area_30, nc_maaf_before, "
                 "nc_similarity, nc_maaf_no_overscan, nc_depth_warp, nc_maaf_depth_warp; default all)")
      ->delimiter(',')
      ->check(CLI::IsMember(known_keys));
  std::string frames_csv;
  app.add_option("--frames-csv", frames_csv,
                 "write one row per frame and method (world, frame, object, OD, IoU, transform, ms)");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  if (!method_keys.empty()) {
    SelectedMethods().clear();
    for (const Method& m : AllMethods()) {
      if (std::find(method_keys.begin(), method_keys.end(), m.key) != method_keys.end()) {
        SelectedMethods().push_back(m);
      }
    }
  }
  const std::string command = svr::bench::CommandLine(argc, argv);
  if (!docs.empty()) svr::bench::CheckDocsWritable(docs);
  // Time per frame on one core, as the target says.
  cv::setNumThreads(1);

  std::mt19937_64 rng(seed);
  std::vector<WorldRun> runs;
  for (const std::string name : {"mocam_city", "agx_indoor"}) {
    WorldBench bench(worlds_dir, name, overscan_px);
    runs.push_back(bench.Run(sequences, frames, rng, images_dir, motion_filter));
    std::cerr << name << ": " << runs.back().frames << " frames scored, " << runs.back().skipped
              << " skipped (object under " << kMinMaskPixels << " px)\n";
  }
  std::vector<std::vector<FrameScore>> all(Methods().size());
  std::vector<FrameBound> bounds;
  int total_frames = 0;
  for (const WorldRun& run : runs) {
    total_frames += run.frames;
    bounds.insert(bounds.end(), run.bounds.begin(), run.bounds.end());
    for (std::size_t m = 0; m < Methods().size(); ++m) {
      all[m].insert(all[m].end(), run.scores[m].begin(), run.scores[m].end());
    }
  }

  if (!frames_csv.empty()) WriteFramesCsv(frames_csv, runs);
  ReportSettings settings;
  settings.sequences = sequences;
  settings.frames = frames;
  settings.overscan_px = overscan_px;
  settings.motion_filter = motion_filter;
  settings.command = command;
  const std::string section = TableISection(runs, all, bounds, total_frames, settings);
  std::cout << section;
  if (!docs.empty()) svr::bench::WriteDocsSection(docs, section);
  return 0;
}
