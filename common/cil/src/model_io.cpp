#include "svr/cil/model_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace svr::cil {

namespace {

std::string ShapeText(c10::IntArrayRef sizes) {
  std::ostringstream out;
  out << sizes;
  return out.str();
}

void Save(CilNetwork& network, const std::string& model_path, const TrainingInfo* training) {
  try {
    torch::save(network, model_path);
  } catch (const c10::Error& error) {
    throw ModelFileError("SaveModel: cannot write " + model_path + ": " + error.what_without_backtrace());
  }
  const std::string side_path = SideFilePath(model_path);
  std::ofstream side(side_path, std::ios::trunc);
  side << SideFileJson(network->config(), training);
  side.close();
  if (!side) throw ModelFileError("SaveModel: cannot write " + side_path);
}

}  // namespace

void SaveModel(CilNetwork& network, const std::string& model_path) { Save(network, model_path, nullptr); }

void SaveModel(CilNetwork& network, const std::string& model_path, const TrainingInfo& training) {
  Save(network, model_path, &training);
}

CilNetwork LoadModel(const std::string& model_path) {
  const NetworkConfig config = ReadSideFile(SideFilePath(model_path));
  if (!std::filesystem::is_regular_file(model_path)) {
    throw ModelFileError("LoadModel: " + model_path + " is not a file (its side file " + SideFilePath(model_path) +
                         " is)");
  }
  CilNetwork network(config);
  // torch::load replaces each tensor by the archive's whatever its shape: note the shapes
  // the side file's network needs and compare after.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& [name, tensor] : NamedTensors(network)) expected.emplace_back(name, tensor.sizes().vec());
  try {
    torch::load(network, model_path);
  } catch (const c10::Error& error) {
    throw ModelFileError("LoadModel: " + model_path + " is not an archive of the network its side file describes: " +
                         error.what_without_backtrace());
  }
  const auto loaded = NamedTensors(network);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& [name, sizes] = expected[i];
    if (loaded[i].second.sizes().vec() != sizes) {
      throw ModelFileError("LoadModel: " + model_path + ": tensor '" + name + "' has shape " +
                           ShapeText(loaded[i].second.sizes()) + ", the network of " + SideFilePath(model_path) +
                           " (width_multiplier " + std::to_string(config.width_multiplier) + ") needs " +
                           ShapeText(sizes));
    }
  }
  network->eval();
  return network;
}

}  // namespace svr::cil
