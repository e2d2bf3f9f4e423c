#include "synthesis_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/DriveStatus.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/SynthesisReport.h"

namespace svr::synthesis {

namespace topics = dds::topics;

namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
// Virtual images whose instance buffer has not come (or the reverse) are kept this many
// stamps deep; the virtual world publishes both within microseconds of each other.
constexpr std::size_t kPartialVirtualKept = 4;

struct RealFrame {
  std_msgs::msg::Header header;
  cv::Mat rgb;
};

struct VirtualFrame {
  cv::Mat rgb;
  cv::Mat instances;
  cv::Mat depth;  // only with depth_warp
};

enum class VirtualPart { kRgb, kInstances, kDepth };

using Pairer = ApproximateTimePairer<RealFrame, VirtualFrame>;

double Seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

std::uint8_t SourceCode(TransformSource source) {
  namespace C = svr_msgs::msg::SynthesisReport_Constants;
  switch (source) {
    case TransformSource::kEstimated: return C::SOURCE_ESTIMATED;
    case TransformSource::kPreviousTransform: return C::SOURCE_PREVIOUS_TRANSFORM;
    case TransformSource::kIdentity: return C::SOURCE_IDENTITY;
    case TransformSource::kNotRequested: return C::SOURCE_NOT_REQUESTED;
  }
  return C::SOURCE_IDENTITY;
}

// An image message as an RGB (rgb8 / bgr8) or 16-bit instance (16UC1 / mono16) cv::Mat of the
// camera's size, or for a virtual image also larger by an overscan margin (OverscanOf); a
// message that is neither throws std::invalid_argument saying why.
void RequireSize(const cv::Mat& mat, const cv::Size& camera, bool is_virtual, const char* what) {
  if (is_virtual) {
    try {
      OverscanOf(mat.size(), camera);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(what) + ": " + e.what() + " (the camera's)");
    }
  } else if (mat.size() != camera) {
    throw std::invalid_argument(std::string(what) + " is " + std::to_string(mat.cols) + "x" +
                                std::to_string(mat.rows) + ", the camera " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height));
  }
}

cv::Mat RgbOf(const sensor_msgs::msg::Image& image, const cv::Size& camera, bool is_virtual, const char* what) {
  if (image.encoding() != "rgb8" && image.encoding() != "bgr8") {
    throw std::invalid_argument(std::string(what) + " must be rgb8 or bgr8, got '" + image.encoding() + "'");
  }
  cv::Mat mat = msgs::ToCvMat(image);
  if (image.encoding() == "bgr8") cv::cvtColor(mat, mat, cv::COLOR_BGR2RGB);
  RequireSize(mat, camera, is_virtual, what);
  return mat;
}

cv::Mat DepthOf(const sensor_msgs::msg::Image& image, const cv::Size& camera) {
  if (image.encoding() != "32FC1") {
    throw std::invalid_argument("virtual depth must be 32FC1, got '" + image.encoding() + "'");
  }
  cv::Mat mat = msgs::ToCvMat(image);
  RequireSize(mat, camera, true, "virtual depth");
  return mat;
}

cv::Mat InstancesOf(const sensor_msgs::msg::Image& image, const cv::Size& camera) {
  if (image.encoding() != "16UC1" && image.encoding() != "mono16") {
    throw std::invalid_argument("virtual instances must be 16UC1, got '" + image.encoding() + "'");
  }
  cv::Mat mat = msgs::ToCvMat(image);
  RequireSize(mat, camera, true, "virtual instances");
  return mat;
}

}  // namespace

struct SynthesisNode::Impl {
  dds::Node& node;
  SynthesisNodeConfig config;

  mutable std::mutex mutex;  // guards everything down to `worker`
  Pairer pairer;
  std::map<std::int64_t, VirtualFrame> partial_virtual;  // by stamp, until image and instances are both in
  std::optional<Pairer::Pair> newest;                    // the worker's next pair
  bool stopping = false;
  std::condition_variable wake;
  CameraIntrinsics camera;                        // the real camera's, as last received
  cv::Size camera_size;
  std::optional<CameraIntrinsics> camera_update;  // from CameraInfo, for the worker to apply
  double speed_mps = 0;
  std::int64_t speed_stamp_ns = kNever;
  double steer_rad = 0;
  std::int64_t steer_stamp_ns = kNever;
  std::vector<std::uint16_t> obstacle_instances;
  SynthesisRunStats stats;
  double total_ms_sum = 0;

  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> ar_image;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::SynthesisReport>> report;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;
  std::thread worker;

  // Only the worker touches the synthesizer.
  Synthesizer synthesizer;

  Impl(dds::Node& n, const SynthesisNodeConfig& c)
      : node(n),
        config(c),
        pairer(c.pairing),
        camera(c.synthesis.camera),
        camera_size(c.synthesis.camera.width, c.synthesis.camera.height),
        synthesizer(c.synthesis) {}

  void CreateEndpoints();
  void Reject(const char* what, const std::exception& e);  // with mutex held
  void OnReal(const sensor_msgs::msg::Image& image);
  void OnVirtual(const sensor_msgs::msg::Image& image, VirtualPart part);
  void Offer(std::vector<Pairer::Pair> pairs);  // with mutex held
  void Work();
  void Process(Pairer::Pair& pair);
  // AR frame @p number and its real frame as PNG into config.save_dir; true if both were written.
  bool Save(std::uint64_t number, const cv::Mat& real_rgb, const cv::Mat& ar_rgb) const;
};

bool SynthesisNode::Impl::Save(std::uint64_t number, const cv::Mat& real_rgb, const cv::Mat& ar_rgb) const {
  char name[32];
  std::snprintf(name, sizeof(name), "%06llu.png", static_cast<unsigned long long>(number));
  try {
    for (const auto& [prefix, rgb] : {std::pair{"ar_", &ar_rgb}, std::pair{"real_", &real_rgb}}) {
      cv::Mat bgr;
      cv::cvtColor(*rgb, bgr, cv::COLOR_RGB2BGR);
      const std::string path = config.save_dir + "/" + prefix + name;
      if (!cv::imwrite(path, bgr)) {
        spdlog::warn("AR frame {} not saved: cannot write {}", number, path);
        return false;
      }
    }
  } catch (const cv::Exception& e) {
    spdlog::warn("AR frame {} not saved: {}", number, e.what());
    return false;
  }
  return true;
}

void SynthesisNode::Impl::Reject(const char* what, const std::exception& e) {
  ++stats.rejected_input;
  node.GetCounter(std::string(what) + " rejected").fetch_add(1);
  // The first of a kind says what is wrong; a steady stream of them would drown the log.
  if (stats.rejected_input == 1 || stats.rejected_input % 100 == 0) {
    spdlog::warn("{} dropped ({} so far): {}", what, stats.rejected_input, e.what());
  }
}

void SynthesisNode::Impl::CreateEndpoints() {
  ar_image = node.CreatePublisher<sensor_msgs::msg::Image>(topics::kArCameraImage, dds::QosOf(topics::kArCameraImage));
  report = node.CreatePublisher<svr_msgs::msg::SynthesisReport>(topics::kSynthesisReport,
                                                                dds::QosOf(topics::kSynthesisReport).WithDepth(20));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
      topics::kRealCameraImage, dds::QosOf(topics::kRealCameraImage),
      [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) { OnReal(image); }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
      topics::kVirtualCameraImage, dds::QosOf(topics::kVirtualCameraImage),
      [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) { OnVirtual(image, VirtualPart::kRgb); }));
  subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
      topics::kVirtualCameraInstances, dds::QosOf(topics::kVirtualCameraInstances),
      [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) {
        OnVirtual(image, VirtualPart::kInstances);
      }));
  if (config.synthesis.depth_warp) {
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::Image>(
        topics::kVirtualCameraDepth, dds::QosOf(topics::kVirtualCameraDepth),
        [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) {
          OnVirtual(image, VirtualPart::kDepth);
        }));
  }
  subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::DriveStatus>(
      topics::kDriveStatus, dds::QosOf(topics::kDriveStatus),
      [this](const svr_msgs::msg::DriveStatus& status, const dds::MessageInfo&) {
        const double steer = static_cast<double>(status.steer());
        if (!std::isfinite(steer)) return;
        std::lock_guard<std::mutex> lock(mutex);
        steer_rad = std::clamp(steer, -1.0, 1.0) * config.max_steer_rad;
        steer_stamp_ns = msgs::ToNanoseconds(status.header().stamp());
      }));
  const char* speed_topic =
      config.speed_source == SpeedSource::kVirtualOdom ? topics::kVirtualOdom : topics::kRealWheelOdom;
  subscriptions.push_back(node.CreateSubscription<nav_msgs::msg::Odometry>(
      speed_topic, dds::QosOf(speed_topic), [this](const nav_msgs::msg::Odometry& odom, const dds::MessageInfo&) {
        const double v = odom.twist().twist().linear().x();  // in the child (base) frame
        if (!std::isfinite(v)) return;
        std::lock_guard<std::mutex> lock(mutex);
        speed_mps = v;
        speed_stamp_ns = msgs::ToNanoseconds(odom.header().stamp());
      }));
  if (config.objects == ObjectSource::kObstacles) {
    subscriptions.push_back(node.CreateSubscription<svr_msgs::msg::ObstacleArray>(
        topics::kVirtualObstacles, dds::QosOf(topics::kVirtualObstacles),
        [this](const svr_msgs::msg::ObstacleArray& obstacles, const dds::MessageInfo&) {
          std::vector<std::uint16_t> instances;
          for (const auto& o : obstacles.obstacles()) instances.push_back(o.instance());
          std::lock_guard<std::mutex> lock(mutex);
          obstacle_instances = std::move(instances);
        }));
  }
  if (config.use_camera_info) {
    subscriptions.push_back(node.CreateSubscription<sensor_msgs::msg::CameraInfo>(
        topics::kRealCameraInfo, dds::QosOf(topics::kRealCameraInfo),
        [this](const sensor_msgs::msg::CameraInfo& info, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex);
          try {
            const msgs::PinholeIntrinsics k = msgs::FromCameraInfo(info);
            if (k.width == camera.width && k.height == camera.height && k.fx == camera.fx && k.fy == camera.fy &&
                k.cx == camera.cx && k.cy == camera.cy) {
              return;
            }
            CameraIntrinsics received = camera;
            received.width = k.width;
            received.height = k.height;
            received.fx = k.fx;
            received.fy = k.fy;
            received.cx = k.cx;
            received.cy = k.cy;
            received.Validate();
            camera = received;
            camera_update = received;
            camera_size = cv::Size(k.width, k.height);
            spdlog::info("real camera: {}x{}, fx {:.1f} fy {:.1f} cx {:.1f} cy {:.1f}", k.width, k.height, k.fx, k.fy,
                         k.cx, k.cy);
          } catch (const std::exception& e) {
            Reject("camera_info", e);
          }
        }));
  }
}

void SynthesisNode::Impl::OnReal(const sensor_msgs::msg::Image& image) {
  std::lock_guard<std::mutex> lock(mutex);
  RealFrame frame;
  try {
    frame.rgb = RgbOf(image, camera_size, false, "real image");
  } catch (const std::exception& e) {
    Reject("real image", e);
    return;
  }
  frame.header = image.header();
  Offer(pairer.AddReal(Seconds(msgs::ToNanoseconds(image.header().stamp())), std::move(frame)));
}

void SynthesisNode::Impl::OnVirtual(const sensor_msgs::msg::Image& image, VirtualPart part) {
  std::lock_guard<std::mutex> lock(mutex);
  const std::int64_t stamp_ns = msgs::ToNanoseconds(image.header().stamp());
  const char* what = part == VirtualPart::kRgb         ? "virtual image"
                     : part == VirtualPart::kInstances ? "virtual instances"
                                                       : "virtual depth";
  cv::Mat mat;
  try {
    switch (part) {
      case VirtualPart::kRgb: mat = RgbOf(image, camera_size, true, what); break;
      case VirtualPart::kInstances: mat = InstancesOf(image, camera_size); break;
      case VirtualPart::kDepth: mat = DepthOf(image, camera_size); break;
    }
  } catch (const std::exception& e) {
    Reject(what, e);
    return;
  }
  VirtualFrame& frame = partial_virtual[stamp_ns];
  (part == VirtualPart::kRgb ? frame.rgb : part == VirtualPart::kInstances ? frame.instances : frame.depth) = mat;
  if (!frame.rgb.empty() && !frame.instances.empty() && (!config.synthesis.depth_warp || !frame.depth.empty())) {
    VirtualFrame complete = std::move(frame);
    partial_virtual.erase(stamp_ns);
    // Older halves will never be completed: their partner was lost.
    while (!partial_virtual.empty() && partial_virtual.begin()->first < stamp_ns) {
      partial_virtual.erase(partial_virtual.begin());
      node.GetCounter("virtual frames incomplete").fetch_add(1);
    }
    Offer(pairer.AddVirtual(Seconds(stamp_ns), std::move(complete)));
  }
  while (partial_virtual.size() > kPartialVirtualKept) {
    partial_virtual.erase(partial_virtual.begin());
    node.GetCounter("virtual frames incomplete").fetch_add(1);
  }
}

void SynthesisNode::Impl::Offer(std::vector<Pairer::Pair> pairs) {
  if (pairs.empty()) return;
  // Only the newest pair is worth compositing; the ones it supersedes are counted.
  stats.skipped_busy += pairs.size() - 1 + (newest ? 1 : 0);
  newest = std::move(pairs.back());
  wake.notify_one();
}

void SynthesisNode::Impl::Work() {
  while (true) {
    Pairer::Pair pair;
    {
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait(lock, [&] { return stopping || newest.has_value(); });
      if (stopping) return;
      pair = std::move(*newest);
      newest.reset();
    }
    Process(pair);
  }
}

void SynthesisNode::Impl::Process(Pairer::Pair& pair) {
  const std::int64_t t_real_ns = msgs::ToNanoseconds(pair.real.header.stamp());
  SynthesisInput input;
  input.real_rgb = pair.real.rgb;
  input.virtual_rgb = pair.virtual_frame.rgb;
  input.virtual_instances = pair.virtual_frame.instances;
  input.virtual_depth = pair.virtual_frame.depth;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (camera_update) {
      SynthesisConfig updated = synthesizer.config();
      updated.camera = *camera_update;
      camera_update.reset();
      try {
        synthesizer = Synthesizer(updated);
      } catch (const std::invalid_argument& e) {
        spdlog::error("camera_info not applied: {}", e.what());
      }
    }
    // MAAF predicts from the latest action; one older than action_max_age_s says nothing
    // about now, so the path is predicted from standing still (min_lookahead_m ahead).
    const auto age_s = [&](std::int64_t stamp_ns) {
      return stamp_ns == kNever ? std::numeric_limits<double>::infinity()
                                : std::abs(Seconds(t_real_ns - stamp_ns));
    };
    DriveAction action;
    if (age_s(speed_stamp_ns) <= config.action_max_age_s) action.speed_mps = speed_mps;
    if (age_s(steer_stamp_ns) <= config.action_max_age_s) action.steer_rad = steer_rad;
    input.actions = {action};
    if (config.objects == ObjectSource::kObstacles) input.virtual_object_ids = obstacle_instances;
  }
  if (config.objects == ObjectSource::kMinInstance) {
    std::set<std::uint16_t> ids;
    for (int y = 0; y < input.virtual_instances.rows; ++y) {
      const auto* row = input.virtual_instances.ptr<std::uint16_t>(y);
      for (int x = 0; x < input.virtual_instances.cols; ++x) {
        if (row[x] >= config.min_instance) ids.insert(row[x]);
      }
    }
    input.virtual_object_ids.assign(ids.begin(), ids.end());
  }
  SynthesisResult result;
  try {
    result = synthesizer.Synthesize(input);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.failed;
    node.GetCounter("synthesis failed").fetch_add(1);
    spdlog::warn("pair at {:.3f} s not composited: {}", Seconds(t_real_ns), e.what());
    return;
  }
  ar_image->Publish(msgs::ToImageMsg(result.ar_rgb, "rgb8", pair.real.header));

  const SynthesisReport& r = result.report;
  svr_msgs::msg::SynthesisReport message;
  message.header(pair.real.header);
  message.virtual_stamp_offset_ms((pair.virtual_stamp_s - pair.real_stamp_s) * 1e3);
  message.matcher(r.matcher);
  message.motion_filter_applied(r.motion_filter_applied);
  message.matches_before_filter(static_cast<std::uint32_t>(r.matches_before_filter));
  message.matches_on_objects(static_cast<std::uint32_t>(r.matches_on_objects));
  message.matches_after_filter(static_cast<std::uint32_t>(r.matches_after_filter));
  message.inliers(static_cast<std::uint32_t>(r.inliers));
  message.transform_model(ToString(r.transform_model));
  for (int i = 0; i < 9; ++i) message.H_real_virtual()[static_cast<std::size_t>(i)] = r.H_real_virtual.val[i];
  message.overscan_px(static_cast<std::uint16_t>(r.overscan_px));
  message.depth_warp_applied(r.depth_warp_applied);
  for (const ObjectWarp& warp : r.object_warps) {
    svr_msgs::msg::ObjectWarp w;
    w.instance(warp.instance_id);
    for (int i = 0; i < 9; ++i) w.H_real_virtual()[static_cast<std::size_t>(i)] = warp.H_real_virtual.val[i];
    message.object_warps().push_back(w);
  }
  message.transform_source(SourceCode(r.transform_source));
  const bool fallback =
      r.transform_source == TransformSource::kPreviousTransform || r.transform_source == TransformSource::kIdentity;
  message.fallback_used(fallback);
  message.rejection(ToString(r.rejection));
  if (r.roi) {
    message.roi_center_x(r.roi->center.x);
    message.roi_center_y(r.roi->center.y);
    message.roi_width(static_cast<float>(r.roi->width_px));
    message.roi_height(static_cast<float>(r.roi->height_px));
    message.roi_shear_rad(static_cast<float>(r.roi->shear_rad));
  }
  message.match_ms(static_cast<float>(r.times.match_ms));
  message.filter_ms(static_cast<float>(r.times.filter_ms));
  message.transform_ms(static_cast<float>(r.times.transform_ms));
  message.segment_ms(static_cast<float>(r.times.segment_ms));
  message.composite_ms(static_cast<float>(r.times.composite_ms));
  message.total_ms(static_cast<float>(r.times.total_ms));
  std::uint64_t number = 0;  // of this AR frame, from 1
  {
    std::lock_guard<std::mutex> lock(mutex);
    number = ++stats.composited;
    if (fallback) ++stats.fallbacks;
    total_ms_sum += r.times.total_ms;
    const PairingCounts& counts = pairer.counts();
    message.paired(counts.paired);
    message.unpaired_real(counts.unpaired_real);
    message.unpaired_virtual(counts.unpaired_virtual);
    message.out_of_order(counts.out_of_order);
    message.skipped_busy(stats.skipped_busy);
    message.rejected_input(stats.rejected_input);
    message.failed(stats.failed);
  }
  report->Publish(message);

  // After publishing, so that saving delays no AR image (it may make the next pair a skipped one).
  if (!config.save_dir.empty() && number % static_cast<std::uint64_t>(config.save_every) == 0) {
    if (Save(number, pair.real.rgb, result.ar_rgb)) {
      std::lock_guard<std::mutex> lock(mutex);
      ++stats.saved;
    } else {
      node.GetCounter("AR frames not saved").fetch_add(1);
    }
  }
}

SynthesisNode::SynthesisNode(dds::Node& node, const SynthesisNodeConfig& config)
    : impl_(std::make_unique<Impl>(node, config)) {
  if (!config.save_dir.empty()) {
    if (config.save_every < 1) {
      throw std::invalid_argument("save_every must be >= 1, got " + std::to_string(config.save_every));
    }
    std::error_code error;
    std::filesystem::create_directories(config.save_dir, error);
    if (!std::filesystem::is_directory(config.save_dir)) {
      throw std::invalid_argument("cannot create the folder '" + config.save_dir + "' for saved AR frames" +
                                  (error ? ": " + error.message() : std::string()));
    }
  }
  impl_->CreateEndpoints();
  impl_->worker = std::thread([this] { impl_->Work(); });
  spdlog::info("synthesis: matcher {}{}{}, pairing within {:.0f} ms, objects from {}",
               ToString(config.synthesis.matcher.kind), config.synthesis.use_motion_filter ? " + MAAF" : "",
               config.synthesis.depth_warp ? " + depth warp (waits for /svr/virtual/camera/depth)" : "",
               config.pairing.max_offset_s * 1e3,
               config.objects == ObjectSource::kObstacles ? "/svr/virtual/obstacles"
                                                          : "instances >= " + std::to_string(config.min_instance));
  if (!config.save_dir.empty()) {
    spdlog::info("saving every {}th AR frame and its real frame to {}", config.save_every, config.save_dir);
  }
}

SynthesisNode::~SynthesisNode() {
  // Stop the callbacks first, then the worker they feed.
  impl_->subscriptions.clear();
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  if (impl_->worker.joinable()) impl_->worker.join();
}

void SynthesisNode::Run(const std::atomic<bool>& stop) {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(impl_->config.progress_period_s));
  auto next_log = std::chrono::steady_clock::now() + period;
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::chrono::steady_clock::now() < next_log) continue;
    next_log += period;
    const SynthesisRunStats s = Stats();
    spdlog::info("synthesis: AR frames {} ({} with a fallback transform) | paired {} | unpaired real {} virtual {} | "
                 "skipped busy {} | rejected {} | failed {} | mean {:.1f} ms",
                 s.composited, s.fallbacks, s.pairing.paired, s.pairing.unpaired_real, s.pairing.unpaired_virtual,
                 s.skipped_busy, s.rejected_input, s.failed, s.mean_total_ms);
  }
}

SynthesisRunStats SynthesisNode::Stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  SynthesisRunStats s = impl_->stats;
  s.pairing = impl_->pairer.counts();
  s.mean_total_ms = s.composited > 0 ? impl_->total_ms_sum / static_cast<double>(s.composited) : 0.0;
  return s;
}

}  // namespace svr::synthesis
