// The synthesis node on a private DDS domain, fed by a test participant: a real frame and the
// virtual frame of the same stamp give an AR image with the virtual object, stamped as the real
// frame; a real frame without a virtual partner is counted and not composited; frames with a
// wrong encoding or size are counted drops, not crashes; with a save folder every N-th AR frame
// and its real frame are written as PNG.
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sensor_msgs/msg/Image.h"
#include "svr/base/config.h"
#include "svr/dds/node.h"
#include "svr/dds/topics.h"
#include "svr/msgs/header.h"
#include "svr/msgs/image.h"
#include "svr/msgs/time.h"
#include "svr_msgs/msg/SynthesisReport.h"
#include "synthesis_node.h"
#include "test_domain.h"

namespace svr::synthesis {
namespace {

using namespace std::chrono_literals;
using svr::testing::WaitUntil;
namespace topics = dds::topics;

constexpr std::int64_t kPairStampNs = 1'000'000'000'123;  // 1000.000000123 s
constexpr std::uint16_t kObjectInstance = 7;
const cv::Rect kObjectBox(140, 150, 40, 30);  // where the virtual object is drawn
const cv::Vec3b kObjectColour(250, 20, 20);

dds::NodeOptions Options(const std::string& name) {
  dds::NodeOptions options;
  options.name = name;
  options.heartbeat_period = 0ms;
  return options;
}

// A textured scene (so that the NC matcher finds matches) shared by both worlds.
cv::Mat Scene() {
  cv::Mat small(24, 32, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(small, cv::RNG::UNIFORM, 0, 255);
  cv::Mat scene;
  cv::resize(small, scene, cv::Size(320, 240), 0, 0, cv::INTER_CUBIC);
  return scene;
}

class SynthesisNodeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { svr::testing::UsePrivateDomain(); }

  void SetUp() override {
    // The shipped configuration, with objects taken from the instance buffer (this test
    // publishes no obstacle list) and the configured intrinsics (no CameraInfo either).
    SynthesisNodeConfig config =
        SynthesisNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/synthesis.yaml");
    config.objects = ObjectSource::kMinInstance;
    config.use_camera_info = false;
    Adjust(config);
    synthesis_node_ = std::make_unique<dds::Node>(Options("svr_synthesis_under_test"));
    synthesis_ = std::make_unique<SynthesisNode>(*synthesis_node_, config);
    test_node_ = std::make_unique<dds::Node>(Options("test_driver"));
    real_ = test_node_->CreatePublisher<sensor_msgs::msg::Image>(topics::kRealCameraImage,
                                                                 dds::QosOf(topics::kRealCameraImage));
    virtual_ = test_node_->CreatePublisher<sensor_msgs::msg::Image>(topics::kVirtualCameraImage,
                                                                    dds::QosOf(topics::kVirtualCameraImage));
    instances_ = test_node_->CreatePublisher<sensor_msgs::msg::Image>(topics::kVirtualCameraInstances,
                                                                      dds::QosOf(topics::kVirtualCameraInstances));
    ar_subscription_ = test_node_->CreateSubscription<sensor_msgs::msg::Image>(
        topics::kArCameraImage, dds::QosOf(topics::kArCameraImage),
        [this](const sensor_msgs::msg::Image& image, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          ar_images_.push_back(image);
        });
    report_subscription_ = test_node_->CreateSubscription<svr_msgs::msg::SynthesisReport>(
        topics::kSynthesisReport, dds::QosOf(topics::kSynthesisReport).WithDepth(20),
        [this](const svr_msgs::msg::SynthesisReport& report, const dds::MessageInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          reports_.push_back(report);
        });
    ASSERT_TRUE(WaitUntil([&] {
      return real_->MatchedReaders() >= 1 && virtual_->MatchedReaders() >= 1 && instances_->MatchedReaders() >= 1 &&
             ar_subscription_->MatchedWriters() >= 1 && report_subscription_->MatchedWriters() >= 1;
    })) << "the synthesis node's endpoints were not discovered";
  }

  /// A fixture's change to the shipped configuration.
  virtual void Adjust(SynthesisNodeConfig& /*config*/) {}

  void TearDown() override {
    synthesis_.reset();  // joins its worker before the participants go
    synthesis_node_.reset();
  }

  void PublishReal(std::int64_t stamp_ns, const cv::Mat& rgb, const std::string& encoding = "rgb8") {
    ASSERT_TRUE(real_->Publish(msgs::ToImageMsg(rgb, encoding, msgs::MakeHeader(stamp_ns, "camera_optical_frame"))));
  }

  void PublishVirtual(std::int64_t stamp_ns, const cv::Mat& rgb, const cv::Mat& instances) {
    const auto header = msgs::MakeHeader(stamp_ns, "camera_optical_frame");
    ASSERT_TRUE(virtual_->Publish(msgs::ToImageMsg(rgb, "rgb8", header)));
    ASSERT_TRUE(instances_->Publish(msgs::ToImageMsg(instances, "16UC1", header)));
  }

  std::size_t ArCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return ar_images_.size();
  }

  // The virtual frame: the scene with a red box, and its instance buffer.
  static void VirtualOf(const cv::Mat& scene, cv::Mat& rgb, cv::Mat& instances) {
    rgb = scene.clone();
    rgb(kObjectBox).setTo(cv::Scalar(kObjectColour[0], kObjectColour[1], kObjectColour[2]));
    instances = cv::Mat::zeros(scene.size(), CV_16UC1);
    instances(kObjectBox).setTo(kObjectInstance);
  }

  std::unique_ptr<dds::Node> synthesis_node_;
  std::unique_ptr<SynthesisNode> synthesis_;
  std::unique_ptr<dds::Node> test_node_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> real_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> virtual_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::Image>> instances_;
  std::unique_ptr<dds::Subscription> ar_subscription_;
  std::unique_ptr<dds::Subscription> report_subscription_;
  std::mutex mutex_;
  std::vector<sensor_msgs::msg::Image> ar_images_;
  std::vector<svr_msgs::msg::SynthesisReport> reports_;
};

TEST_F(SynthesisNodeTest, PairAtOneStampGivesAnArImageWithTheObjectAndTheRealStamp) {
  const cv::Mat scene = Scene();
  cv::Mat virtual_rgb;
  cv::Mat instances;
  VirtualOf(scene, virtual_rgb, instances);
  // Camera topics are best effort: a sample written right after discovery may be lost, so
  // the pair is sent again (same stamps) until an AR image comes.
  bool arrived = false;
  for (int attempt = 0; attempt < 3 && !arrived; ++attempt) {
    PublishVirtual(kPairStampNs, virtual_rgb, instances);
    PublishReal(kPairStampNs, scene);
    arrived = WaitUntil([&] { return ArCount() >= 1; }, 4s);
  }
  const SynthesisRunStats stats = synthesis_->Stats();
  ASSERT_TRUE(arrived) << "no AR image; paired " << stats.pairing.paired << ", unpaired real "
                       << stats.pairing.unpaired_real << ", rejected " << stats.rejected_input << ", failed "
                       << stats.failed;

  std::lock_guard<std::mutex> lock(mutex_);
  const sensor_msgs::msg::Image& ar = ar_images_.front();
  EXPECT_EQ(msgs::ToNanoseconds(ar.header().stamp()), kPairStampNs);
  EXPECT_EQ(ar.header().frame_id(), "camera_optical_frame");
  EXPECT_EQ(ar.encoding(), "rgb8");
  const cv::Mat ar_rgb = msgs::ToCvMat(ar);
  ASSERT_EQ(ar_rgb.size(), scene.size());
  // The object's interior is the virtual colour (the feather is 1.5 px; 4 px in is solid).
  const cv::Rect interior(kObjectBox.x + 4, kObjectBox.y + 4, kObjectBox.width - 8, kObjectBox.height - 8);
  const cv::Scalar inside = cv::mean(ar_rgb(interior));
  EXPECT_NEAR(inside[0], kObjectColour[0], 3);
  EXPECT_NEAR(inside[1], kObjectColour[1], 3);
  EXPECT_NEAR(inside[2], kObjectColour[2], 3);
  // Away from the object the AR image is the real image.
  const cv::Rect far_away(10, 10, 60, 60);
  EXPECT_EQ(cv::norm(ar_rgb(far_away), scene(far_away), cv::NORM_INF), 0.0);
}

TEST_F(SynthesisNodeTest, ReportDescribesThePairWithTheRealHeader) {
  const cv::Mat scene = Scene();
  cv::Mat virtual_rgb;
  cv::Mat instances;
  VirtualOf(scene, virtual_rgb, instances);
  bool arrived = false;
  for (int attempt = 0; attempt < 3 && !arrived; ++attempt) {  // best effort: see above
    PublishReal(kPairStampNs, scene);
    PublishVirtual(kPairStampNs, virtual_rgb, instances);
    arrived = WaitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return !reports_.empty();
        },
        4s);
  }
  ASSERT_TRUE(arrived) << "no report";
  std::lock_guard<std::mutex> lock(mutex_);
  const svr_msgs::msg::SynthesisReport& report = reports_.front();
  EXPECT_EQ(msgs::ToNanoseconds(report.header().stamp()), kPairStampNs);
  EXPECT_EQ(report.matcher(), "nc");
  EXPECT_TRUE(report.motion_filter_applied());
  EXPECT_EQ(report.transform_model(), "similarity");  // the RoI model (deploy/config/synthesis.yaml)
  EXPECT_GE(report.paired(), 1U);
  EXPECT_EQ(report.unpaired_real(), 0U);
  EXPECT_DOUBLE_EQ(report.virtual_stamp_offset_ms(), 0.0);
  EXPECT_GT(report.total_ms(), 0.0F);
  EXPECT_GE(report.matches_before_filter(), report.matches_after_filter());
  // Identical scenes: whatever the source, the transform used is (near) identity.
  const auto& H = report.H_real_virtual();
  EXPECT_NEAR(H[0], 1.0, 0.02);
  EXPECT_NEAR(H[2], 0.0, 1.0);
  EXPECT_NEAR(H[4], 1.0, 0.02);
  EXPECT_NEAR(H[5], 0.0, 1.0);
  EXPECT_NEAR(H[8], 1.0, 1e-9);
}

TEST_F(SynthesisNodeTest, RealFrameWithoutVirtualPartnerIsCountedNotComposited) {
  const cv::Mat scene = Scene();
  cv::Mat virtual_rgb;
  cv::Mat instances;
  VirtualOf(scene, virtual_rgb, instances);
  // A real frame, then the virtual frame of an instant 0.5 s later: farther than
  // pairing.max_offset_s (33 ms), so the real frame has no partner.
  // Best effort: sent again (a second later each time) until a real frame was judged.
  for (int attempt = 0; attempt < 5 && synthesis_->Stats().pairing.unpaired_real == 0; ++attempt) {
    const std::int64_t t_ns = kPairStampNs + attempt * 1'000'000'000LL;
    PublishReal(t_ns, scene);
    PublishVirtual(t_ns + 500'000'000, virtual_rgb, instances);
    WaitUntil([&] { return synthesis_->Stats().pairing.unpaired_real >= 1; }, 2s);
  }
  ASSERT_GE(synthesis_->Stats().pairing.unpaired_real, 1U)
      << "unpaired real frames: " << synthesis_->Stats().pairing.unpaired_real;
  std::this_thread::sleep_for(300ms);  // time for a (wrong) AR image to arrive
  EXPECT_EQ(ArCount(), 0U);
  const SynthesisRunStats stats = synthesis_->Stats();
  EXPECT_EQ(stats.pairing.paired, 0U);
  EXPECT_EQ(stats.composited, 0U);
}

TEST_F(SynthesisNodeTest, WrongEncodingsAndSizesAreCountedDrops) {
  const cv::Mat scene = Scene();
  cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(90));
  cv::Mat small_rgb(120, 160, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat small_instances = cv::Mat::zeros(120, 160, CV_16UC1);
  const auto count = [&](const char* name) { return synthesis_node_->GetCounter(name).load(); };
  const auto each_counted = [&] {
    return count("real image rejected") >= 1 && count("virtual image rejected") >= 1 &&
           count("virtual instances rejected") >= 1;
  };
  // Camera topics are best effort: a sample written right after discovery may be lost, so
  // the bad frames are sent again until each kind has been counted.
  for (int attempt = 0; attempt < 5 && !each_counted(); ++attempt) {
    PublishReal(kPairStampNs, gray, "mono8");                    // not a colour image
    PublishVirtual(kPairStampNs, small_rgb, small_instances);  // not the camera's size
    WaitUntil(each_counted, 2s);
  }
  ASSERT_TRUE(each_counted()) << "rejected: " << synthesis_->Stats().rejected_input;
  std::this_thread::sleep_for(200ms);  // let any duplicate still on its way arrive
  // Every rejected sample is counted once, under its reason, and nothing is composited.
  EXPECT_EQ(synthesis_->Stats().rejected_input,
            count("real image rejected") + count("virtual image rejected") + count("virtual instances rejected"));
  EXPECT_EQ(ArCount(), 0U);
  EXPECT_EQ(synthesis_->Stats().pairing.paired, 0U);
  // The node still works: a good pair afterwards is composited.
  cv::Mat virtual_rgb;
  cv::Mat instances;
  VirtualOf(scene, virtual_rgb, instances);
  bool arrived = false;
  for (int attempt = 0; attempt < 3 && !arrived; ++attempt) {
    PublishVirtual(kPairStampNs + 100'000'000, virtual_rgb, instances);
    PublishReal(kPairStampNs + 100'000'000, scene);
    arrived = WaitUntil([&] { return ArCount() >= 1; }, 4s);
  }
  ASSERT_TRUE(arrived) << "no AR image after the bad frames";
  EXPECT_GE(synthesis_->Stats().pairing.paired, 1U);
}

TEST_F(SynthesisNodeTest, SavesEveryNthArFrameWithItsRealFrameAsPng) {
  const std::string dir = ::testing::TempDir() + "/svr_synthesis_saved_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  SynthesisNodeConfig config =
      SynthesisNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/synthesis.yaml");
  config.objects = ObjectSource::kMinInstance;
  config.use_camera_info = false;
  config.save_dir = dir + "/ar";  // created by the node
  config.save_every = 2;
  synthesis_.reset();
  synthesis_ = std::make_unique<SynthesisNode>(*synthesis_node_, config);
  ASSERT_TRUE(WaitUntil([&] {
    return real_->MatchedReaders() >= 1 && virtual_->MatchedReaders() >= 1 && instances_->MatchedReaders() >= 1;
  })) << "the new synthesis node's readers were not discovered";

  const cv::Mat scene = Scene();
  cv::Mat virtual_rgb;
  cv::Mat instances;
  VirtualOf(scene, virtual_rgb, instances);
  // Pairs 100 ms apart until four AR frames came (best effort: a pair may be lost).
  for (int pair = 0; pair < 20 && synthesis_->Stats().composited < 4; ++pair) {
    const std::int64_t stamp = kPairStampNs + pair * 100'000'000LL;
    PublishVirtual(stamp, virtual_rgb, instances);
    PublishReal(stamp, scene);
    std::this_thread::sleep_for(150ms);  // more than the worker needs per pair: none is skipped as busy
  }
  ASSERT_GE(synthesis_->Stats().composited, 4U);
  ASSERT_TRUE(WaitUntil([&] { return synthesis_->Stats().saved >= 2; }, 5s));
  // AR frames 2 and 4 were saved, 1 and 3 were not.
  for (const char* absent : {"ar_000001.png", "real_000001.png", "ar_000003.png"}) {
    EXPECT_FALSE(std::filesystem::exists(config.save_dir + "/" + absent)) << absent;
  }
  const cv::Mat real_png = cv::imread(config.save_dir + "/real_000002.png");  // BGR
  const cv::Mat ar_png = cv::imread(config.save_dir + "/ar_000004.png");
  ASSERT_FALSE(real_png.empty());
  ASSERT_FALSE(ar_png.empty());
  cv::Mat scene_bgr;
  cv::cvtColor(scene, scene_bgr, cv::COLOR_RGB2BGR);
  EXPECT_EQ(cv::norm(real_png, scene_bgr, cv::NORM_INF), 0.0) << "the real frame is saved as it came";
  const cv::Rect interior(kObjectBox.x + 4, kObjectBox.y + 4, kObjectBox.width - 8, kObjectBox.height - 8);
  const cv::Scalar inside = cv::mean(ar_png(interior));
  EXPECT_NEAR(inside[2], kObjectColour[0], 3);  // the virtual object, R of RGB is the third of BGR
  EXPECT_NEAR(inside[0], kObjectColour[2], 3);
  std::filesystem::remove_all(dir);
}

TEST_F(SynthesisNodeTest, RefusesABadSaveRequestNamingIt) {
  SynthesisNodeConfig config =
      SynthesisNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/synthesis.yaml");
  config.save_dir = ::testing::TempDir() + "/svr_synthesis_saved_bad_" + std::to_string(::getpid());
  config.save_every = 0;
  synthesis_.reset();
  EXPECT_THAT([&] { SynthesisNode node(*synthesis_node_, config); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("save_every must be >= 1, got 0")));
  // A folder below a regular file cannot be created.
  const std::string file = ::testing::TempDir() + "/svr_synthesis_not_a_dir_" + std::to_string(::getpid());
  std::ofstream(file) << "x";
  config.save_dir = file + "/ar";
  config.save_every = 5;
  EXPECT_THAT([&] { SynthesisNode node(*synthesis_node_, config); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("cannot create the folder '" + file + "/ar' for saved AR frames")));
  std::filesystem::remove(file);
}

class SynthesisNodeDepthWarpTest : public SynthesisNodeTest {
 protected:
  void Adjust(SynthesisNodeConfig& config) override { config.synthesis.depth_warp = true; }
};

// With the depth warp the node waits for a virtual frame's depth before it pairs it, and the
// report carries the overscan and the object's own warp. The virtual frame has a 16 px
// overscan margin; its central part is the real scene, 2 m ahead everywhere.
TEST_F(SynthesisNodeDepthWarpTest, AVirtualFrameWaitsForItsDepthAndTheReportHasTheObjectsWarp) {
  constexpr int kOverscan = 16;
  auto depth_publisher = test_node_->CreatePublisher<sensor_msgs::msg::Image>(
      topics::kVirtualCameraDepth, dds::QosOf(topics::kVirtualCameraDepth));
  ASSERT_TRUE(WaitUntil([&] { return depth_publisher->MatchedReaders() >= 1; })) << "depth not subscribed";
  const cv::Mat scene = Scene();
  cv::Mat central_rgb;
  cv::Mat central_instances;
  VirtualOf(scene, central_rgb, central_instances);
  cv::Mat virtual_rgb;
  cv::Mat instances;
  cv::copyMakeBorder(central_rgb, virtual_rgb, kOverscan, kOverscan, kOverscan, kOverscan, cv::BORDER_REFLECT);
  cv::copyMakeBorder(central_instances, instances, kOverscan, kOverscan, kOverscan, kOverscan, cv::BORDER_CONSTANT,
                     cv::Scalar(0));
  const cv::Mat depth(virtual_rgb.size(), CV_32FC1, cv::Scalar(2.0F));
  // Without its depth the frame is not complete: no AR image.
  PublishVirtual(kPairStampNs, virtual_rgb, instances);
  PublishReal(kPairStampNs, scene);
  EXPECT_FALSE(WaitUntil([&] { return ArCount() >= 1; }, 1s)) << "composited without the depth";
  bool arrived = false;
  for (int attempt = 0; attempt < 3 && !arrived; ++attempt) {  // best effort: see above
    PublishVirtual(kPairStampNs + attempt + 1, virtual_rgb, instances);
    ASSERT_TRUE(depth_publisher->Publish(
        msgs::ToImageMsg(depth, "32FC1", msgs::MakeHeader(kPairStampNs + attempt + 1, "camera_optical_frame"))));
    PublishReal(kPairStampNs + attempt + 1, scene);
    arrived = WaitUntil(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return !reports_.empty() && !ar_images_.empty();
        },
        4s);
  }
  ASSERT_TRUE(arrived) << "no AR image with the depth; rejected " << synthesis_->Stats().rejected_input << ", failed "
                       << synthesis_->Stats().failed;
  std::lock_guard<std::mutex> lock(mutex_);
  const svr_msgs::msg::SynthesisReport& report = reports_.front();
  EXPECT_EQ(report.overscan_px(), kOverscan);
  ASSERT_TRUE(report.depth_warp_applied());
  ASSERT_EQ(report.object_warps().size(), 1U);
  EXPECT_EQ(report.object_warps()[0].instance(), kObjectInstance);
  // Identical scenes: the object's warp only removes the margin.
  const auto& H = report.object_warps()[0].H_real_virtual();
  EXPECT_NEAR(H[0], 1.0, 0.02);
  EXPECT_NEAR(H[2], -kOverscan, 1.0);
  EXPECT_NEAR(H[4], 1.0, 0.02);
  EXPECT_NEAR(H[5], -kOverscan, 1.0);
  const cv::Mat ar_rgb = msgs::ToCvMat(ar_images_.front());
  ASSERT_EQ(ar_rgb.size(), scene.size());
  const cv::Rect interior(kObjectBox.x + 4, kObjectBox.y + 4, kObjectBox.width - 8, kObjectBox.height - 8);
  EXPECT_NEAR(cv::mean(ar_rgb(interior))[0], kObjectColour[0], 3);
}

}  // namespace
}  // namespace svr::synthesis
