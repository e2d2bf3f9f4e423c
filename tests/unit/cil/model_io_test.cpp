// Save, load and export (svr/cil/model_io.h, side_file.h) and single-thread inference
// (svr/cil/inference.h): a model loaded back gives identical outputs; a side file that
// disagrees with this build or with its archive is refused naming what differs; the .npy
// files read back (header parsed here, independently of the writer) equal the weights;
// Decide is crop -> network -> branch -> post-processing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "cil_test_util.h"
#include "svr/base/config.h"
#include "svr/cil/inference.h"
#include "svr/cil/input.h"
#include "svr/cil/model_io.h"

namespace svr::cil {
namespace {

using test::Batch;
using test::OneThreadTest;
using test::RandomBatch;
using test::Reduced;
using test::ScratchDir;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using ModelIoTest = OneThreadTest;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::trunc) << text; }

/// A reduced network from seed 5, trained one step so the batch-norm running statistics are
/// not their initial values (a loader that dropped buffers would then differ).
CilNetwork TrainedReduced() {
  torch::manual_seed(5);
  CilNetwork network{Reduced()};
  network->train();
  const Batch batch = RandomBatch(4, 6);
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(1e-3));
  const CilOutput output = network->forward(batch.image, batch.speed);
  const torch::Tensor loss = (output.actions - 0.5).square().mean() + output.speed.square().mean();
  adam.zero_grad();
  loss.backward();
  adam.step();
  network->eval();
  return network;
}

TEST_F(ModelIoTest, ALoadedModelGivesIdenticalOutputs) {
  const ScratchDir dir("load");
  CilNetwork network = TrainedReduced();
  const std::string path = dir.Path("policy.pt");
  SaveModel(network, path);
  EXPECT_TRUE(std::filesystem::is_regular_file(SideFilePath(path)));
  CilNetwork loaded = LoadModel(path);
  EXPECT_FALSE(loaded->is_training());
  EXPECT_DOUBLE_EQ(loaded->config().width_multiplier, 0.25);
  const Batch batch = RandomBatch(3, 7);
  const torch::NoGradGuard no_grad;
  const CilOutput expected = network->forward(batch.image, batch.speed);
  const CilOutput actual = loaded->forward(batch.image, batch.speed);
  EXPECT_TRUE(torch::equal(expected.actions, actual.actions));
  EXPECT_TRUE(torch::equal(expected.speed, actual.speed));
}

TEST_F(ModelIoTest, TheSideFileKeepsTheNetworkConfig) {
  const ScratchDir dir("config");
  NetworkConfig config = Reduced();
  config.image_fc_dropout = 0.25;
  config.speed_scale_mps = 0.7;
  CilNetwork network(config);
  const std::string path = dir.Path("policy.pt");
  SaveModel(network, path);
  const NetworkConfig read = ReadSideFile(SideFilePath(path));
  EXPECT_DOUBLE_EQ(read.width_multiplier, 0.25);
  EXPECT_DOUBLE_EQ(read.image_fc_dropout, 0.25);
  EXPECT_DOUBLE_EQ(read.speed_scale_mps, 0.7);
  const std::string side = ReadText(SideFilePath(path));
  EXPECT_THAT(side, HasSubstr("\"crop\": {"));
  EXPECT_THAT(side, HasSubstr("\"top\": 40"));
  EXPECT_THAT(side, HasSubstr("\"parameter_count\": 437909"));
}

/// Saves a reduced model, replaces @p from by @p to in its side file, and returns the model path.
std::string SavedWithEditedSideFile(const ScratchDir& dir, const std::string& from, const std::string& to) {
  CilNetwork network{Reduced()};
  const std::string path = dir.Path("policy.pt");
  SaveModel(network, path);
  const std::string side = ReadText(SideFilePath(path));
  EXPECT_NE(side.find(from), std::string::npos) << from;
  WriteText(SideFilePath(path), std::regex_replace(side, std::regex(from), to));
  return path;
}

TEST_F(ModelIoTest, RefusesASideFileWithAnotherCrop) {
  const ScratchDir dir("crop");
  const std::string path = SavedWithEditedSideFile(dir, "\"top\": 40", "\"top\": 64");
  EXPECT_THAT([&] { LoadModel(path); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("policy.pt.json"), HasSubstr("input.crop.top"),
                                               HasSubstr("is 64"), HasSubstr("has 40"))));
}

TEST_F(ModelIoTest, RefusesASideFileWithAnotherCommandNumbering) {
  const ScratchDir dir("commands");
  const std::string path = SavedWithEditedSideFile(dir, "\"cil\": 3", "\"cil\": 1");
  EXPECT_THAT([&] { LoadModel(path); }, ThrowsMessage<ConfigError>(HasSubstr("commands.left.cil")));
}

TEST_F(ModelIoTest, RefusesAnArchiveOfAnotherWidth) {
  // The side file says full width (and its derived sizes agree), the archive holds the reduced
  // network: every tensor would load, at the wrong shape.
  const ScratchDir dir("width");
  CilNetwork reduced{Reduced()};
  const std::string path = dir.Path("policy.pt");
  SaveModel(reduced, path);
  WriteText(SideFilePath(path), SideFileJson(NetworkConfig{}));
  EXPECT_THAT([&] { LoadModel(path); },
              ThrowsMessage<ModelFileError>(AllOf(HasSubstr("'conv1.weight' has shape [8, 3, 5, 5]"),
                                                  HasSubstr("needs [32, 3, 5, 5]"))));
}

TEST_F(ModelIoTest, RefusesAnEditedWidthWhoseSizesDisagree) {
  const ScratchDir dir("edited");
  const std::string path = SavedWithEditedSideFile(dir, "\"width_multiplier\": 0.25", "\"width_multiplier\": 0.5");
  EXPECT_THAT([&] { LoadModel(path); }, ThrowsMessage<ConfigError>(HasSubstr("architecture.conv_channels")));
}

TEST_F(ModelIoTest, RefusesAMissingSideFileOrArchive) {
  const ScratchDir dir("missing");
  EXPECT_THROW(LoadModel(dir.Path("none.pt")), ConfigError);
  CilNetwork network{Reduced()};
  const std::string path = dir.Path("policy.pt");
  SaveModel(network, path);
  std::filesystem::remove(path);
  EXPECT_THAT([&] { LoadModel(path); }, ThrowsMessage<ModelFileError>(HasSubstr("is not a file")));
  WriteText(path, "not an archive");
  EXPECT_THAT([&] { LoadModel(path); }, ThrowsMessage<ModelFileError>(HasSubstr("is not an archive")));
}

/// A .npy file parsed by its format's definition: magic, version 1.0, header, float32 data.
struct Npy {
  std::string descr;
  bool fortran_order = true;
  std::vector<std::int64_t> shape;
  std::size_t header_end = 0;
  std::vector<float> values;
};

Npy ReadNpy(const std::string& path) {
  const std::string bytes = ReadText(path);
  Npy npy;
  EXPECT_EQ(bytes.substr(0, 6), std::string("\x93NUMPY"));
  EXPECT_EQ(bytes[6], 1);
  EXPECT_EQ(bytes[7], 0);
  const auto header_length = static_cast<std::size_t>(static_cast<unsigned char>(bytes[8]) |
                                                      (static_cast<unsigned char>(bytes[9]) << 8));
  const std::string header = bytes.substr(10, header_length);
  npy.header_end = 10 + header_length;
  EXPECT_EQ(header.back(), '\n');
  std::smatch match;
  if (std::regex_search(header, match, std::regex("'descr': '([^']*)'"))) npy.descr = match[1];
  npy.fortran_order = header.find("'fortran_order': False") == std::string::npos;
  if (std::regex_search(header, match, std::regex("'shape': \\(([^)]*)\\)"))) {
    const std::string dims = match[1];
    const std::regex number("[0-9]+");
    for (auto it = std::sregex_iterator(dims.begin(), dims.end(), number); it != std::sregex_iterator(); ++it) {
      npy.shape.push_back(std::stoll(it->str()));
    }
  }
  const std::size_t count = (bytes.size() - npy.header_end) / sizeof(float);
  npy.values.resize(count);
  std::memcpy(npy.values.data(), bytes.data() + npy.header_end, count * sizeof(float));
  return npy;
}

TEST_F(ModelIoTest, ExportedNpyFilesHoldTheWeights) {
  const ScratchDir dir("npy");
  CilNetwork network = TrainedReduced();
  const std::string folder = dir.Path("weights");
  ExportNpy(network, folder);
  const std::string index = ReadText(folder + "/index.json");
  EXPECT_THAT(index, HasSubstr("\"name\": \"conv1.weight\""));
  EXPECT_THAT(index, HasSubstr("\"shape\": [8, 3, 5, 5]"));
  EXPECT_THAT(index, HasSubstr("\"kind\": \"buffer\""));
  EXPECT_THAT(index, HasSubstr("\"bn1.num_batches_tracked\""));  // under "skipped"
  EXPECT_NO_THROW(ConfigNode::LoadFile(folder + "/index.json"));   // well-formed JSON (YAML reads it)
  int files = 0;
  for (const auto& [name, tensor] : NamedTensors(network)) {
    if (!tensor.is_floating_point()) {
      EXPECT_FALSE(std::filesystem::exists(folder + "/" + name + ".npy")) << name;
      continue;
    }
    ++files;
    const Npy npy = ReadNpy(folder + "/" + name + ".npy");
    EXPECT_EQ(npy.descr, "<f4") << name;
    EXPECT_FALSE(npy.fortran_order) << name;
    EXPECT_EQ(npy.header_end % 64, 0U) << name;
    EXPECT_EQ(npy.shape, tensor.sizes().vec()) << name;
    const torch::Tensor flat = tensor.detach().contiguous().view({-1});
    ASSERT_EQ(npy.values.size(), static_cast<std::size_t>(flat.numel())) << name;
    EXPECT_EQ(std::memcmp(npy.values.data(), flat.data_ptr<float>(), npy.values.size() * sizeof(float)), 0) << name;
  }
  EXPECT_GT(files, 60);  // 8 convs x 2 + 8 norms x 4 + 5 FCs x 2 + 5 branches x 6 = 88
}

TEST_F(ModelIoTest, OneDimensionalShapesAreWrittenAsPythonTuples) {
  const ScratchDir dir("tuple");
  CilNetwork network{Reduced()};
  ExportNpy(network, dir.Path("weights"));
  const std::string bytes = ReadText(dir.Path("weights") + "/conv1.bias.npy");
  EXPECT_THAT(bytes, HasSubstr("'shape': (8,), }"));
}

TEST_F(ModelIoTest, ExportNeverOverwrites) {
  const ScratchDir dir("overwrite");
  CilNetwork network{Reduced()};
  const std::string folder = dir.Path("weights");
  ExportNpy(network, folder);
  EXPECT_THAT([&] { ExportNpy(network, folder); }, ThrowsMessage<ModelFileError>(HasSubstr("not an empty folder")));
}

TEST_F(ModelIoTest, DecideIsCropNetworkBranchAndPostProcessing) {
  const ScratchDir dir("decide");
  CilNetwork network = TrainedReduced();
  const std::string path = dir.Path("policy.pt");
  SaveModel(network, path);
  InferenceConfig config;
  config.post_processing.speed_limit_mps = 0.5;
  CilInference inference(path, config);
  EXPECT_DOUBLE_EQ(inference.network_config().width_multiplier, 0.25);

  cv::Mat camera(kCameraHeight, kCameraWidth, CV_8UC3);
  cv::randu(camera, cv::Scalar::all(0), cv::Scalar::all(256));
  const double speed_mps = 0.3;
  const torch::NoGradGuard no_grad;
  const CilOutput output = network->forward(ImageTensor({CropAndResize(camera)}), SpeedTensor({speed_mps}, network->config()));
  for (const Command command : kCommands) {
    const Decision decision = inference.Decide(camera, speed_mps, command);
    const torch::Tensor branch = output.actions[0][BranchIndex(command)];
    EXPECT_FLOAT_EQ(static_cast<float>(decision.network.steer), branch[kSteer].item<float>()) << ToString(command);
    EXPECT_FLOAT_EQ(static_cast<float>(decision.network.throttle), branch[kThrottle].item<float>());
    EXPECT_FLOAT_EQ(static_cast<float>(decision.network.brake), branch[kBrake].item<float>());
    const Action expected = PostProcess(decision.network, speed_mps, config.post_processing);
    EXPECT_DOUBLE_EQ(decision.action.throttle, expected.throttle);
    EXPECT_DOUBLE_EQ(decision.action.brake, expected.brake);
    EXPECT_FLOAT_EQ(static_cast<float>(decision.predicted_speed_mps), output.speed[0][0].item<float>());
  }
  // Above the limit the post-processing cuts the throttle.
  EXPECT_DOUBLE_EQ(inference.Decide(camera, 0.6, Command::kFollowLane).action.throttle, 0.0);
  EXPECT_THAT([&] { inference.Decide(cv::Mat(88, 200, CV_8UC3), speed_mps, Command::kLeft); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("got 200 x 88")));
}

}  // namespace
}  // namespace svr::cil
