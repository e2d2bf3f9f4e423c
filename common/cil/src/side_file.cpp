#include "svr/cil/side_file.h"

#include <stdexcept>
#include <string>
#include <vector>

#include "side_file_object.h"
#include "svr/base/config.h"
#include "svr/cil/command.h"
#include "svr/cil/input.h"

namespace svr::cil {

namespace {

using detail::JsonArray;
using detail::JsonInteger;
using detail::JsonNumber;
using detail::JsonObject;
using detail::JsonString;

// What input.h and network.h hard-code, as the side file names it.
constexpr const char* kCameraEncoding = "rgb8";
constexpr const char* kResizeInterpolation = "area";  // cv::INTER_AREA
constexpr const char* kLayout = "CHW";
constexpr const char* kImageNormalisation = "value / 255";
const std::vector<std::string> kActionNames = {"steer", "throttle", "brake"};
const std::vector<std::string> kActionActivations = {"tanh", "sigmoid", "sigmoid"};
constexpr const char* kSpeedActivation = "linear";

template <std::size_t N>
std::vector<int> ToVector(const std::array<int, N>& values) {
  return {values.begin(), values.end()};
}

std::string IntegerArray(const std::vector<int>& values) {
  std::vector<std::string> items;
  for (const int value : values) items.push_back(JsonInteger(value));
  return JsonArray(items);
}

std::string StringArray(const std::vector<std::string>& values) {
  std::vector<std::string> items;
  for (const std::string& value : values) items.push_back(JsonString(value));
  return JsonArray(items);
}

std::string Text(int value) { return std::to_string(value); }
std::string Text(std::int64_t value) { return std::to_string(value); }
std::string Text(const std::string& value) { return "'" + value + "'"; }
std::string Text(const std::vector<int>& values) { return IntegerArray(values); }
std::string Text(const std::vector<std::string>& values) { return StringArray(values); }

/// Reads required @p key of @p node and throws unless it equals @p expected.
template <class T>
void Expect(const ConfigNode& node, const std::string& key, const T& expected) {
  const T value = node.Get<T>(key);
  if (value == expected) return;
  throw node.Error(key, "is " + Text(value) + ", but this build's CIL network has " + Text(expected) +
                            ": the model was made for another network or input");
}

}  // namespace

namespace detail {

JsonObject SideFileObject(const NetworkConfig& config, const TrainingInfo* training) {
  const LayerSizes sizes = LayerSizesOf(config);
  JsonObject network;
  network.Add("width_multiplier", JsonNumber(config.width_multiplier))
      .Add("conv_dropout", JsonNumber(config.conv_dropout))
      .Add("image_fc_dropout", JsonNumber(config.image_fc_dropout))
      .Add("speed_fc_dropout", JsonNumber(config.speed_fc_dropout))
      .Add("join_fc_dropout", JsonNumber(config.join_fc_dropout))
      .Add("branch_fc1_dropout", JsonNumber(config.branch_fc1_dropout))
      .Add("branch_fc2_dropout", JsonNumber(config.branch_fc2_dropout))
      .Add("speed_scale_mps", JsonNumber(config.speed_scale_mps));
  JsonObject architecture;
  architecture.Add("conv_channels", IntegerArray(ToVector(sizes.conv_channels)))
      .Add("conv_kernels", IntegerArray(ToVector(kConvKernels)))
      .Add("conv_strides", IntegerArray(ToVector(kConvStrides)))
      .Add("image_fc", JsonInteger(sizes.image_fc))
      .Add("speed_fc", JsonInteger(sizes.speed_fc))
      .Add("join_fc", JsonInteger(sizes.join_fc))
      .Add("branch_fc", JsonInteger(sizes.branch_fc))
      .Add("parameter_count", JsonInteger(ParameterCount(config)))
      .Add("actions", StringArray(kActionNames))
      .Add("action_activations", StringArray(kActionActivations))
      .Add("speed_activation", JsonString(kSpeedActivation));
  JsonObject camera;
  camera.Add("width", JsonInteger(kCameraWidth))
      .Add("height", JsonInteger(kCameraHeight))
      .Add("encoding", JsonString(kCameraEncoding));
  JsonObject crop;
  crop.Add("left", JsonInteger(kCropLeft))
      .Add("top", JsonInteger(kCropTop))
      .Add("width", JsonInteger(kCropWidth))
      .Add("height", JsonInteger(kCropHeight));
  JsonObject resize;
  resize.Add("width", JsonInteger(kInputWidth))
      .Add("height", JsonInteger(kInputHeight))
      .Add("interpolation", JsonString(kResizeInterpolation));
  JsonObject input;
  input.Add("camera", camera)
      .Add("crop", crop)
      .Add("resize", resize)
      .Add("channels", JsonInteger(kInputChannels))
      .Add("layout", JsonString(kLayout))
      .Add("image_normalisation", JsonString(kImageNormalisation));
  JsonObject commands;
  for (const Command command : kCommands) {
    JsonObject entry;
    entry.Add("cil", JsonInteger(static_cast<int>(command))).Add("branch", JsonInteger(BranchIndex(command)));
    commands.Add(ToString(command), entry);
  }
  JsonObject root;
  root.Add("format", JsonString(kModelFormat))
      .Add("version", JsonInteger(kModelFormatVersion))
      .Add("network", network)
      .Add("architecture", architecture)
      .Add("input", input)
      .Add("commands", commands);
  if (training != nullptr) {
    std::vector<std::string> datasets;
    for (const TrainedDataset& dataset : training->datasets) {
      JsonObject entry;
      entry.Add("folder", JsonString(dataset.folder))
          .Add("content_hash", JsonString(dataset.content_hash))
          .Add("samples", JsonInteger(dataset.samples));
      datasets.push_back(entry.Dump(3));
    }
    JsonObject section;
    section.Add("datasets", JsonArray(datasets))
        .Add("iterations", JsonInteger(training->iterations))
        .Add("seed", JsonInteger(training->seed))
        .Add("batch_size", JsonInteger(training->batch_size))
        .Add("validation_fraction", JsonNumber(training->validation_fraction));
    if (training->validation_loss) section.Add("validation_loss", JsonNumber(*training->validation_loss));
    section.Add("git_commit", JsonString(training->git_commit));
    root.Add("training", section);
  }
  return root;
}

}  // namespace detail

std::string SideFilePath(const std::string& model_path) { return model_path + ".json"; }

std::string SideFileJson(const NetworkConfig& config, const TrainingInfo* training) {
  return detail::SideFileObject(config, training).Dump() + "\n";
}

NetworkConfig ReadSideFile(const std::string& side_file_path) {
  const ConfigNode root = ConfigNode::LoadFile(side_file_path);
  Expect<std::string>(root, "format", kModelFormat);
  Expect<int>(root, "version", kModelFormatVersion);
  const ConfigNode network = root.Child("network");
  const NetworkConfig config = NetworkConfig::FromConfig(network);
  const LayerSizes sizes = LayerSizesOf(config);
  const ConfigNode architecture = root.Child("architecture");
  Expect(architecture, "conv_channels", ToVector(sizes.conv_channels));
  Expect(architecture, "conv_kernels", ToVector(kConvKernels));
  Expect(architecture, "conv_strides", ToVector(kConvStrides));
  Expect(architecture, "image_fc", sizes.image_fc);
  Expect(architecture, "speed_fc", sizes.speed_fc);
  Expect(architecture, "join_fc", sizes.join_fc);
  Expect(architecture, "branch_fc", sizes.branch_fc);
  Expect(architecture, "parameter_count", ParameterCount(config));
  Expect(architecture, "actions", kActionNames);
  Expect(architecture, "action_activations", kActionActivations);
  Expect<std::string>(architecture, "speed_activation", kSpeedActivation);
  const ConfigNode input = root.Child("input");
  const ConfigNode camera = input.Child("camera");
  Expect(camera, "width", kCameraWidth);
  Expect(camera, "height", kCameraHeight);
  Expect<std::string>(camera, "encoding", kCameraEncoding);
  const ConfigNode crop = input.Child("crop");
  Expect(crop, "left", kCropLeft);
  Expect(crop, "top", kCropTop);
  Expect(crop, "width", kCropWidth);
  Expect(crop, "height", kCropHeight);
  const ConfigNode resize = input.Child("resize");
  Expect(resize, "width", kInputWidth);
  Expect(resize, "height", kInputHeight);
  Expect<std::string>(resize, "interpolation", kResizeInterpolation);
  Expect(input, "channels", kInputChannels);
  Expect<std::string>(input, "layout", kLayout);
  Expect<std::string>(input, "image_normalisation", kImageNormalisation);
  const ConfigNode commands = root.Child("commands");
  for (const Command command : kCommands) {
    const ConfigNode entry = commands.Child(ToString(command));
    Expect(entry, "cil", static_cast<int>(command));
    Expect(entry, "branch", BranchIndex(command));
  }
  // Informational, read by ReadTrainingInfo: Has() marks it known without entering it.
  (void)root.Has("training");
  root.RejectUnknownKeys();
  return config;
}

std::optional<TrainingInfo> ReadTrainingInfo(const std::string& side_file_path) {
  ReadSideFile(side_file_path);
  const ConfigNode root = ConfigNode::LoadFile(side_file_path);
  const std::optional<ConfigNode> section = root.OptionalChild("training");
  if (!section) return std::nullopt;
  TrainingInfo info;
  for (const ConfigNode& entry : section->ChildList("datasets")) {
    TrainedDataset dataset;
    dataset.folder = entry.Get<std::string>("folder");
    dataset.content_hash = entry.Get<std::string>("content_hash");
    dataset.samples = entry.Get<std::int64_t>("samples");
    info.datasets.push_back(dataset);
  }
  info.iterations = section->Get<std::int64_t>("iterations");
  info.seed = section->Get<std::int64_t>("seed");
  info.batch_size = section->Get<std::int64_t>("batch_size");
  info.validation_fraction = section->Get<double>("validation_fraction");
  if (section->Has("validation_loss")) info.validation_loss = section->Get<double>("validation_loss");
  info.git_commit = section->Get<std::string>("git_commit");
  return info;
}

}  // namespace svr::cil
