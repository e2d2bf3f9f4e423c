#include "svr/eval/bag_datasets.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "dataset_manifest.h"
#include "svr/bag/bag_reader.h"
#include "svr/dataset/dataset_writer.h"
#include "svr/dds/cdr.h"
#include "svr/dds/topics.h"
#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"
#include "svr/msgs/time.h"
#include "svr/synthesis/drive_action_latch.h"
#include "svr/synthesis/real_camera.h"
#include "svr/synthesis/synthesizer.h"
#include "svr/synthesis/virtual_frame_joiner.h"
#include "svr_msgs/msg/DriveStatusPubSubTypes.h"
#include "svr_msgs/msg/ObstacleArrayPubSubTypes.h"

namespace svr::eval {
namespace {

namespace fs = std::filesystem;
namespace topics = dds::topics;
using V = DatasetVariant;

// A real frame waiting for its virtual partner, with the labels it had when it arrived.
struct RealFrame {
  cv::Mat rgb;
  std::int64_t stamp_ns = 0;
  std::optional<dataset::DatasetRow> row;
};

using Pairer = synthesis::ApproximateTimePairer<RealFrame, synthesis::VirtualFrame>;

bool Synthesized(V variant) { return variant == V::kNoRegistration || variant == V::kSvr; }

synthesis::SynthesisConfig RegistrationOf(const synthesis::SynthesisConfig& config, V variant) {
  return variant == V::kNoRegistration ? synthesis::WithoutRegistration(config) : synthesis::WithSvrRegistration(config);
}

void RequireTopics(const BagSynthesisOptions& options, const bag::BagInfo& info) {
  const auto type_of = [&](const std::string& name) -> std::optional<std::string> {
    for (const auto& [topic, count] : info.topics) {
      if (topic.name == name) return topic.type;
    }
    return std::nullopt;
  };
  std::vector<std::pair<std::string, std::string>> required = {
      {topics::kRealCameraImage, "sensor_msgs/msg/Image"}};
  const bool needs_virtual = std::any_of(options.variants.begin(), options.variants.end(),
                                         [](V v) { return v != V::kReal; });
  if (needs_virtual) {
    required.emplace_back(topics::kVirtualCameraImage, "sensor_msgs/msg/Image");
    required.emplace_back(topics::kVirtualCameraInstances, "sensor_msgs/msg/Image");
    if (options.synthesis.synthesis.depth_warp) required.emplace_back(topics::kVirtualCameraDepth, "sensor_msgs/msg/Image");
  }
  for (const auto& [name, type] : required) {
    const std::optional<std::string> found = type_of(name);
    if (!found) {
      std::string images;
      for (const auto& [topic, count] : info.topics) {
        if (topic.type == "sensor_msgs/msg/Image") images += (images.empty() ? "" : ", ") + topic.name;
      }
      throw std::invalid_argument("dataset synthesize: the bag " + options.bag + " has no " + name +
                                  " (its image topics: " + (images.empty() ? "none" : images) + ")");
    }
    if (*found != type) {
      throw std::invalid_argument("dataset synthesize: topic " + name + " has type " + *found + ", not " + type);
    }
  }
}

void CheckOutputFolder(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec) || !fs::is_empty(dir, ec)) {
    throw std::invalid_argument("dataset synthesize: output '" + dir +
                                "' already exists and is not an empty folder; a dataset is never overwritten");
  }
}

class Synthesis {
 public:
  explicit Synthesis(const BagSynthesisOptions& options)
      : options_(options),
        camera_(options.synthesis.synthesis.camera),
        actions_(options.synthesis.max_steer_rad, options.synthesis.action_max_age_s),
        joiner_(options.synthesis.synthesis.depth_warp),
        pairer_(options.synthesis.pairing),
        tracker_(options.topics) {
    for (V variant : options.variants) {
      writers_[variant] = std::make_unique<dataset::DatasetWriter>(
          (fs::path(options.output_dir) / VariantName(variant)).string(), options.png_compression);
      stats_.variants[variant];
      if (Synthesized(variant)) {
        synthesizers_.emplace(variant, synthesis::Synthesizer(RegistrationOf(options.synthesis.synthesis, variant)));
        stats_.synthesis_failed[variant] = 0;
      }
    }
  }

  void Run(const BagSynthesisProgress& progress) {
    const auto started = std::chrono::steady_clock::now();
    bag::BagReader reader(options_.bag);
    const bag::BagInfo info = reader.Info();
    std::uint64_t selected = 0, read = 0;
    for (const auto& [topic, count] : info.topics) selected += count;
    const auto max_age_ns = static_cast<std::int64_t>(std::llround(options_.max_age_s * 1e9));
    while (auto message = reader.ReadNext()) {
      ++read;
      const std::string& topic = message->topic;
      const std::int64_t now_ns = message->receive_time_ns;
      if (topic == topics::kRealCameraImage) {
        OnReal(message->serialized, now_ns, max_age_ns);
        if (progress && options_.progress_every > 0 && stats_.real_frames % options_.progress_every == 0) {
          progress(stats_, selected > 0 ? static_cast<double>(read) / static_cast<double>(selected) : 1.0);
        }
      } else if (topic == topics::kVirtualCameraImage) {
        OnVirtual(message->serialized, synthesis::VirtualPart::kRgb);
      } else if (topic == topics::kVirtualCameraInstances) {
        OnVirtual(message->serialized, synthesis::VirtualPart::kInstances);
      } else if (topic == topics::kVirtualCameraDepth && options_.synthesis.synthesis.depth_warp) {
        OnVirtual(message->serialized, synthesis::VirtualPart::kDepth);
      } else {
        OnSide(topic, message->serialized, now_ns);
      }
    }
    stats_.pairing = pairer_.counts();
    stats_.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }

  BagSynthesisStats Commit() {
    for (auto& [variant, writer] : writers_) {
      stats_.variants[variant].content_hash = writer->ContentHash();
      writer->Commit(Manifest(variant));
    }
    WriteTopManifest();
    return stats_;
  }

 private:
  template <class PubSubType, class Message>
  bool Decode(const std::vector<std::uint8_t>& cdr, Message& message) {
    if (dds::DecodeCdr<PubSubType>(cdr, message)) return true;
    ++stats_.decode_failures;
    return false;
  }

  void OnSide(const std::string& topic, const std::vector<std::uint8_t>& cdr, std::int64_t now_ns) {
    if (!tracker_.Observe(topic, cdr, now_ns)) ++stats_.decode_failures;
    const char* speed_topic = options_.synthesis.speed_source == synthesis::SpeedSource::kVirtualOdom
                                  ? topics::kVirtualOdom
                                  : topics::kRealWheelOdom;
    if (topic == topics::kDriveStatus) {
      svr_msgs::msg::DriveStatus status;
      if (Decode<svr_msgs::msg::DriveStatusPubSubType>(cdr, status)) {
        actions_.SetAppliedSteer(msgs::ToNanoseconds(status.header().stamp()), static_cast<double>(status.steer()));
      }
    } else if (topic == speed_topic) {
      nav_msgs::msg::Odometry odom;
      if (Decode<nav_msgs::msg::OdometryPubSubType>(cdr, odom)) {
        actions_.SetSpeed(msgs::ToNanoseconds(odom.header().stamp()), odom.twist().twist().linear().x());
      }
    } else if (topic == topics::kVirtualObstacles) {
      svr_msgs::msg::ObstacleArray obstacles;
      if (Decode<svr_msgs::msg::ObstacleArrayPubSubType>(cdr, obstacles)) {
        obstacle_instances_.clear();
        for (const auto& obstacle : obstacles.obstacles()) obstacle_instances_.push_back(obstacle.instance());
      }
    } else if (topic == topics::kRealCameraInfo && options_.synthesis.use_camera_info) {
      sensor_msgs::msg::CameraInfo info;
      if (!Decode<sensor_msgs::msg::CameraInfoPubSubType>(cdr, info)) return;
      try {
        // K and the size from the CameraInfo; distortion and mount as configured (the service's rule).
        const geometry::CameraIntrinsics k = msgs::FromCameraInfo(info);
        synthesis::MountedCamera received = camera_.intrinsics();
        received.width = k.width;
        received.height = k.height;
        received.fx = k.fx;
        received.fy = k.fy;
        received.cx = k.cx;
        received.cy = k.cy;
        if (camera_.Receive(received)) {
          for (auto& [variant, synthesizer] : synthesizers_) synthesizer.SetCamera(camera_.intrinsics());
        }
      } catch (const std::exception&) {
        ++stats_.rejected_images;  // a CameraInfo that does not describe a valid camera
      }
    }
  }

  void OnReal(const std::vector<std::uint8_t>& cdr, std::int64_t now_ns, std::int64_t max_age_ns) {
    ++stats_.real_frames;
    sensor_msgs::msg::Image image;
    if (!Decode<sensor_msgs::msg::ImagePubSubType>(cdr, image)) return;
    RealFrame frame;
    try {
      frame.rgb = msgs::RgbFromImage(image, "real image");
      synthesis::RequireRealImageSize(frame.rgb, camera_.image_size(), "real image");
    } catch (const std::exception&) {
      ++stats_.rejected_images;
      return;
    }
    frame.stamp_ns = msgs::ToNanoseconds(image.header().stamp());
    if (const auto reason = tracker_.MissingOrStale(now_ns, max_age_ns)) {
      ++stats_.unlabelled[static_cast<std::size_t>(*reason)];
    } else {
      frame.row = tracker_.Row(now_ns, frame.stamp_ns);
      if (writers_.count(V::kReal) > 0) Write(V::kReal, frame.rgb, *frame.row);
    }
    const bool needs_pairs = std::any_of(writers_.begin(), writers_.end(), [](const auto& w) { return w.first != V::kReal; });
    if (!needs_pairs) return;
    try {
      Process(pairer_.AddReal(static_cast<double>(frame.stamp_ns) * 1e-9, std::move(frame)));
    } catch (const std::invalid_argument&) {
      ++stats_.rejected_images;  // a non-finite stamp cannot happen from integers; kept for the pairer's contract
    }
  }

  void OnVirtual(const std::vector<std::uint8_t>& cdr, synthesis::VirtualPart part) {
    sensor_msgs::msg::Image image;
    if (!Decode<sensor_msgs::msg::ImagePubSubType>(cdr, image)) return;
    cv::Mat mat;
    try {
      switch (part) {
        case synthesis::VirtualPart::kRgb: mat = msgs::RgbFromImage(image, NameOf(part)); break;
        case synthesis::VirtualPart::kInstances: mat = msgs::InstancesFromImage(image, NameOf(part)); break;
        case synthesis::VirtualPart::kDepth: mat = msgs::DepthFromImage(image, NameOf(part)); break;
      }
      synthesis::RequireVirtualImageSize(mat, camera_.image_size(), NameOf(part));
    } catch (const std::exception&) {
      ++stats_.rejected_images;
      return;
    }
    synthesis::VirtualFrameJoiner::Joined joined = joiner_.Add(msgs::ToNanoseconds(image.header().stamp()), part, std::move(mat));
    if (!joined.complete) return;
    ++stats_.virtual_frames;
    const std::int64_t stamp_ns = msgs::ToNanoseconds(image.header().stamp());
    Process(pairer_.AddVirtual(static_cast<double>(stamp_ns) * 1e-9, std::move(*joined.complete)));
  }

  void Process(std::vector<Pairer::Pair> pairs) {
    for (Pairer::Pair& pair : pairs) {
      if (!pair.real.row) continue;  // counted as unlabelled when it arrived
      const dataset::DatasetRow& row = *pair.real.row;
      const synthesis::VirtualFrame& v = pair.virtual_frame;
      if (writers_.count(V::kVirtual) > 0) {
        const int mx = (v.rgb.cols - pair.real.rgb.cols) / 2, my = (v.rgb.rows - pair.real.rgb.rows) / 2;
        Write(V::kVirtual, v.rgb(cv::Rect(mx, my, pair.real.rgb.cols, pair.real.rgb.rows)), row);
      }
      synthesis::SynthesisInput input;
      input.real_rgb = pair.real.rgb;
      input.virtual_rgb = v.rgb;
      input.virtual_instances = v.instances;
      input.virtual_depth = v.depth;
      input.actions = {actions_.At(pair.real.stamp_ns)};
      for (auto& [variant, synthesizer] : synthesizers_) {
        try {
          input.virtual_object_ids = synthesis::ObjectIdsFor(options_.synthesis, v.instances, obstacle_instances_);
          Write(variant, synthesizer.Synthesize(input).ar_rgb, row);
        } catch (const std::exception&) {
          ++stats_.synthesis_failed[variant];
        }
      }
    }
  }

  void Write(V variant, const cv::Mat& rgb, const dataset::DatasetRow& row) {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    writers_.at(variant)->Write(bgr, row);
    CountRow(stats_.variants[variant], row);
  }

  void Source(YAML::Emitter& out) const {
    out << YAML::Key << "source_bag" << YAML::Value << fs::absolute(options_.bag).lexically_normal().string();
    out << YAML::Key << "max_age_s" << YAML::Value << options_.max_age_s;
    out << YAML::Key << "pairing_max_offset_s" << YAML::Value << options_.synthesis.pairing.max_offset_s;
    out << YAML::Key << "real_frames" << YAML::Value << stats_.real_frames;
    out << YAML::Key << "virtual_frames" << YAML::Value << stats_.virtual_frames;
    out << YAML::Key << "paired" << YAML::Value << pairer_.counts().paired;
    out << YAML::Key << "unpaired_real" << YAML::Value << pairer_.counts().unpaired_real;
    out << YAML::Key << "rejected_images" << YAML::Value << stats_.rejected_images;
    out << YAML::Key << "decode_failures" << YAML::Value << stats_.decode_failures;
    out << YAML::Key << "unlabelled" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (std::size_t i = 0; i < dataset::kSkipReasonCount; ++i) {
      out << YAML::Key << dataset::SkipReasonName(static_cast<dataset::SkipReason>(i)) << YAML::Value
          << stats_.unlabelled[i];
    }
    out << YAML::EndMap;
  }

  std::string Manifest(V variant) const {
    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "svr_dataset 1 (images/*.png + index.csv)";
    out << YAML::Key << "source" << YAML::Value << "svr dataset synthesize (offline from a bag)";
    out << YAML::Key << "variant" << YAML::Value << VariantName(variant);
    out << YAML::Key << "registration" << YAML::Value
        << (variant == V::kSvr ? "NC + MAAF" : variant == V::kNoRegistration ? "none (identity transform)" : "none");
    Source(out);
    if (Synthesized(variant)) out << YAML::Key << "synthesis_failed" << YAML::Value << stats_.synthesis_failed.at(variant);
    EmitCounts(out, stats_.variants.at(variant));
    out << YAML::Key << "columns" << YAML::Value << YAML::Flow << dataset::DatasetColumns();
    out << YAML::EndMap;
    return out.c_str();
  }

  void WriteTopManifest() const {
    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "svr_datasets 1 (one svr_dataset folder per variant)";
    Source(out);
    out << YAML::Key << "variants" << YAML::Value << YAML::BeginMap;
    for (const auto& [variant, counts] : stats_.variants) {
      out << YAML::Key << VariantName(variant) << YAML::Value << YAML::BeginMap;
      EmitCounts(out, counts);
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
    WriteFileAtomically((fs::path(options_.output_dir) / "manifest.yaml").string(), std::string(out.c_str()) + "\n");
  }

  const BagSynthesisOptions& options_;
  synthesis::RealCamera camera_;
  synthesis::DriveActionLatch actions_;
  synthesis::VirtualFrameJoiner joiner_;
  Pairer pairer_;
  dataset::LabelTracker tracker_;
  std::vector<std::uint16_t> obstacle_instances_;
  std::map<V, std::unique_ptr<dataset::DatasetWriter>> writers_;
  std::map<V, synthesis::Synthesizer> synthesizers_;
  BagSynthesisStats stats_;
};

}  // namespace

void BagSynthesisOptions::Validate() const {
  const auto fail = [](const std::string& message) { throw std::invalid_argument("BagSynthesisOptions." + message); };
  if (bag.empty()) fail("bag must be named");
  if (output_dir.empty()) fail("output_dir must be named");
  if (variants.empty()) fail("variants must name at least one variant");
  for (std::size_t i = 0; i < variants.size(); ++i) {
    if (variants[i] == V::kEnhancedSvr) {
      fail("variants: enhanced_svr needs the simulator's background changes (svr dataset build), not a bag");
    }
    if (std::count(variants.begin(), variants.end(), variants[i]) > 1) {
      fail(std::string("variants lists ") + VariantName(variants[i]) + " twice");
    }
  }
  if (!(max_age_s > 0) || !std::isfinite(max_age_s)) {
    std::ostringstream os;
    os << "max_age_s must be > 0 s (got " << max_age_s << ")";
    fail(os.str());
  }
  if (png_compression < 0 || png_compression > 9) fail("png_compression must be 0-9");
  synthesis.pairing.Validate();
  synthesis.synthesis.Validate();
}

BagSynthesisStats SynthesizeBagDatasets(const BagSynthesisOptions& options, const BagSynthesisProgress& progress) {
  options.Validate();
  if (!fs::exists(options.bag)) throw std::invalid_argument("dataset synthesize: bag '" + options.bag + "' does not exist");
  {
    bag::BagReader probe(options.bag);
    RequireTopics(options, probe.Info());
  }
  CheckOutputFolder(options.output_dir);
  Synthesis synthesis(options);
  synthesis.Run(progress);
  return synthesis.Commit();
}

}  // namespace svr::eval
