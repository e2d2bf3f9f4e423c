#include "synthesis_node.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "conversions.h"
#include "svr/dds/topics.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr/synthesis/ar_frame_saver.h"
#include "svr/synthesis/drive_action_latch.h"
#include "svr/synthesis/newest_slot.h"
#include "svr/synthesis/real_camera.h"
#include "svr/synthesis/virtual_frame_joiner.h"
#include "svr_msgs/msg/DriveStatus.h"

namespace svr::synthesis {

namespace topics = dds::topics;

namespace {

constexpr double kSecondsPerNs = 1e-9;
constexpr int kReportQueueDepth = 20;  // a reader that falls behind still gets the last 20 reports
constexpr auto kRunPollPeriod = std::chrono::milliseconds(100);

struct RealFrame {
  std_msgs::msg::Header header;
  cv::Mat rgb;
};

using Pairer = ApproximateTimePairer<RealFrame, VirtualFrame>;

double Seconds(std::int64_t ns) { return static_cast<double>(ns) * kSecondsPerNs; }

}  // namespace

struct SynthesisNode::Impl {
  dds::Node& node;
  SynthesisNodeConfig config;

  mutable std::mutex mutex;  // guards everything down to `worker`
  Pairer pairer;
  VirtualFrameJoiner joiner;
  NewestSlot<Pairer::Pair> newest;  // the worker's next pair
  bool stopping = false;
  std::condition_variable wake;
  RealCamera camera;
  DriveActionLatch actions;
  std::vector<std::uint16_t> obstacle_instances;
  RunStatsRecorder stats;

  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> ar_image;
  std::unique_ptr<dds::Publisher<svr_msgs::msg::SynthesisReport>> report;
  std::vector<std::unique_ptr<dds::Subscription>> subscriptions;
  std::thread worker;

  // Only the worker touches the synthesizer and the saver.
  Synthesizer synthesizer;
  std::optional<ArFrameSaver> saver;  // with config.save_dir

  Impl(dds::Node& n, const SynthesisNodeConfig& c)
      : node(n),
        config(c),
        pairer(c.pairing),
        joiner(c.synthesis.depth_warp),
        camera(c.synthesis.camera),
        actions(c.max_steer_rad, c.action_max_age_s),
        synthesizer(c.synthesis) {}

  void CreateEndpoints();
  template <typename Message, typename Callback>
  void Subscribe(const char* topic, Callback callback);
  void Reject(const char* what, const std::exception& e);  // with mutex held
  void OnReal(const sensor_msgs::msg::Image& image);
  void OnVirtual(const sensor_msgs::msg::Image& image, VirtualPart part);
  void OnCameraInfo(const sensor_msgs::msg::CameraInfo& info);
  void Offer(std::vector<Pairer::Pair> pairs);  // with mutex held
  void ApplyCameraUpdate();                     // with mutex held
  void Work();
  void Process(Pairer::Pair& pair);
};

void SynthesisNode::Impl::Reject(const char* what, const std::exception& e) {
  const bool worth_a_line = stats.AddRejected();
  node.GetCounter(std::string(what) + " rejected").fetch_add(1);
  if (worth_a_line) spdlog::warn("{} dropped ({} so far): {}", what, stats.rejected_input(), e.what());
}

template <typename Message, typename Callback>
void SynthesisNode::Impl::Subscribe(const char* topic, Callback callback) {
  subscriptions.push_back(node.CreateSubscription<Message>(
      topic, dds::QosOf(topic), [callback](const Message& message, const dds::MessageInfo&) { callback(message); }));
}

void SynthesisNode::Impl::CreateEndpoints() {
  using sensor_msgs::msg::Image;
  ar_image = node.CreatePublisher<Image>(topics::kArCameraImage, dds::QosOf(topics::kArCameraImage));
  report = node.CreatePublisher<svr_msgs::msg::SynthesisReport>(
      topics::kSynthesisReport, dds::QosOf(topics::kSynthesisReport).WithDepth(kReportQueueDepth));
  Subscribe<Image>(topics::kRealCameraImage, [this](const Image& image) { OnReal(image); });
  Subscribe<Image>(topics::kVirtualCameraImage, [this](const Image& image) { OnVirtual(image, VirtualPart::kRgb); });
  Subscribe<Image>(topics::kVirtualCameraInstances,
                   [this](const Image& image) { OnVirtual(image, VirtualPart::kInstances); });
  if (config.synthesis.depth_warp) {
    Subscribe<Image>(topics::kVirtualCameraDepth,
                     [this](const Image& image) { OnVirtual(image, VirtualPart::kDepth); });
  }
  Subscribe<svr_msgs::msg::DriveStatus>(topics::kDriveStatus, [this](const svr_msgs::msg::DriveStatus& status) {
    std::lock_guard<std::mutex> lock(mutex);
    actions.SetAppliedSteer(msgs::ToNanoseconds(status.header().stamp()), static_cast<double>(status.steer()));
  });
  const char* speed_topic =
      config.speed_source == SpeedSource::kVirtualOdom ? topics::kVirtualOdom : topics::kRealWheelOdom;
  Subscribe<nav_msgs::msg::Odometry>(speed_topic, [this](const nav_msgs::msg::Odometry& odom) {
    std::lock_guard<std::mutex> lock(mutex);
    actions.SetSpeed(msgs::ToNanoseconds(odom.header().stamp()), ForwardSpeedOf(odom));
  });
  if (config.objects == ObjectSource::kObstacles) {
    using svr_msgs::msg::ObstacleArray;
    Subscribe<ObstacleArray>(topics::kVirtualObstacles, [this](const ObstacleArray& obstacles) {
      std::vector<std::uint16_t> instances = InstanceIdsOf(obstacles);
      std::lock_guard<std::mutex> lock(mutex);
      obstacle_instances = std::move(instances);
    });
  }
  if (config.use_camera_info) {
    using sensor_msgs::msg::CameraInfo;
    Subscribe<CameraInfo>(topics::kRealCameraInfo, [this](const CameraInfo& info) { OnCameraInfo(info); });
  }
}

void SynthesisNode::Impl::OnReal(const sensor_msgs::msg::Image& image) {
  std::lock_guard<std::mutex> lock(mutex);
  RealFrame frame{image.header(), cv::Mat()};
  try {
    frame.rgb = msgs::RgbFromImage(image, "real image");
    RequireRealImageSize(frame.rgb, camera.image_size(), "real image");
  } catch (const std::exception& e) {
    Reject("real image", e);
    return;
  }
  Offer(pairer.AddReal(Seconds(msgs::ToNanoseconds(image.header().stamp())), std::move(frame)));
}

void SynthesisNode::Impl::OnVirtual(const sensor_msgs::msg::Image& image, VirtualPart part) {
  std::lock_guard<std::mutex> lock(mutex);
  const std::int64_t stamp_ns = msgs::ToNanoseconds(image.header().stamp());
  cv::Mat mat;
  try {
    mat = VirtualPartFromImageMsg(image, part);
    RequireVirtualImageSize(mat, camera.image_size(), NameOf(part));
  } catch (const std::exception& e) {
    Reject(NameOf(part), e);
    return;
  }
  VirtualFrameJoiner::Joined joined = joiner.Add(stamp_ns, part, std::move(mat));
  if (joined.complete) Offer(pairer.AddVirtual(Seconds(stamp_ns), std::move(*joined.complete)));
  if (joined.dropped_incomplete > 0) {
    node.GetCounter("virtual frames incomplete").fetch_add(joined.dropped_incomplete);
  }
}

void SynthesisNode::Impl::OnCameraInfo(const sensor_msgs::msg::CameraInfo& info) {
  std::lock_guard<std::mutex> lock(mutex);
  try {
    if (!camera.Receive(IntrinsicsFromCameraInfo(info, camera.intrinsics()))) return;
  } catch (const std::exception& e) {
    Reject("camera_info", e);
    return;
  }
  spdlog::info("real camera: {}", DescribePinhole(camera.intrinsics()));
}

void SynthesisNode::Impl::Offer(std::vector<Pairer::Pair> pairs) {
  if (pairs.empty()) return;
  stats.AddSkippedBusy(newest.Offer(std::move(pairs)));  // only the newest is worth compositing
  wake.notify_one();
}

void SynthesisNode::Impl::Work() {
  while (true) {
    Pairer::Pair pair;
    {
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait(lock, [&] { return stopping || newest.has_value(); });
      if (stopping) return;
      pair = std::move(*newest.Take());
    }
    Process(pair);
  }
}

void SynthesisNode::Impl::ApplyCameraUpdate() {
  const std::optional<MountedCamera> update = camera.TakeUpdate();
  if (!update) return;
  try {
    synthesizer.SetCamera(*update);
  } catch (const std::invalid_argument& e) {
    spdlog::error("camera_info not applied: {}", e.what());
  }
}

void SynthesisNode::Impl::Process(Pairer::Pair& pair) {
  const std::int64_t t_real_ns = msgs::ToNanoseconds(pair.real.header.stamp());
  SynthesisInput input;
  input.real_rgb = pair.real.rgb;
  input.virtual_rgb = pair.virtual_frame.rgb;
  input.virtual_instances = pair.virtual_frame.instances;
  input.virtual_depth = pair.virtual_frame.depth;
  std::vector<std::uint16_t> obstacles;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ApplyCameraUpdate();
    input.actions = {actions.At(t_real_ns)};
    if (config.objects == ObjectSource::kObstacles) obstacles = obstacle_instances;
  }
  SynthesisResult result;
  try {
    input.virtual_object_ids = ObjectIdsFor(config, input.virtual_instances, obstacles);
    result = synthesizer.Synthesize(input);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.AddFailed();
    node.GetCounter("synthesis failed").fetch_add(1);
    spdlog::warn("pair at {:.3f} s not composited: {}", Seconds(t_real_ns), e.what());
    return;
  }
  ar_image->Publish(msgs::ToImageMsg(result.ar_rgb, "rgb8", pair.real.header));
  std::uint64_t number = 0;  // of this AR frame, from 1
  SynthesisRunStats counts;
  {
    std::lock_guard<std::mutex> lock(mutex);
    number = stats.AddComposited(result.report);
    counts = stats.Snapshot(pairer.counts());
  }
  report->Publish(
      ToSynthesisReportMsg(result.report, pair.real.header, pair.virtual_stamp_s - pair.real_stamp_s, counts));

  // After publishing, so that saving delays no AR image (it may make the next pair a skipped one).
  if (saver && saver->Saves(number)) {
    if (const std::optional<std::string> error = saver->Save(number, pair.real.rgb, result.ar_rgb)) {
      spdlog::warn("AR frame {} not saved: {}", number, *error);
      node.GetCounter("AR frames not saved").fetch_add(1);
    } else {
      std::lock_guard<std::mutex> lock(mutex);
      stats.AddSaved();
    }
  }
}

SynthesisNode::SynthesisNode(dds::Node& node, const SynthesisNodeConfig& config)
    : impl_(std::make_unique<Impl>(node, config)) {
  if (!config.save_dir.empty()) impl_->saver.emplace(config.save_dir, config.save_every);
  impl_->CreateEndpoints();
  impl_->worker = std::thread([this] { impl_->Work(); });
  spdlog::info("{}", DescribeConfig(config));
  if (impl_->saver) {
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
    std::this_thread::sleep_for(kRunPollPeriod);
    if (std::chrono::steady_clock::now() < next_log) continue;
    next_log += period;
    spdlog::info("{}", ProgressLine(Stats()));
  }
}

SynthesisRunStats SynthesisNode::Stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats.Snapshot(impl_->pairer.counts());
}

}  // namespace svr::synthesis
