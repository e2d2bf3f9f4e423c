// ExportNpy (svr/cil/model_io.h): one NumPy .npy (format 1.0) per float tensor, and index.json.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "json_writer.h"
#include "side_file_object.h"
#include "svr/cil/model_io.h"

namespace svr::cil {

namespace {

namespace fs = std::filesystem;
using detail::JsonArray;
using detail::JsonInteger;
using detail::JsonObject;
using detail::JsonString;

constexpr char kNpyMagic[] = "\x93NUMPY";
constexpr std::size_t kNpyMagicLength = 6;
constexpr std::size_t kNpyPreambleLength = kNpyMagicLength + 2 + 2;  // magic, version, header length
/// NumPy pads the preamble + header to a multiple of 64 bytes (numpy/lib/format.py ARRAY_ALIGN).
constexpr std::size_t kNpyAlignment = 64;
constexpr const char* kIndexFile = "index.json";

/// The .npy header dict for a float32 little-endian C-order array of @p shape, padded with
/// spaces and ended by '\n' so that preamble + header is a multiple of kNpyAlignment.
std::string NpyHeader(const std::vector<std::int64_t>& shape) {
  std::string dims;
  for (std::size_t i = 0; i < shape.size(); ++i) dims += (i == 0 ? "" : ", ") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";  // Python's one-element tuple: (512,)
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  const std::size_t unpadded = kNpyPreambleLength + header.size() + 1;
  header.append((kNpyAlignment - unpadded % kNpyAlignment) % kNpyAlignment, ' ');
  return header + "\n";
}

bool IsLittleEndian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

void WriteNpy(const fs::path& file, const torch::Tensor& tensor) {
  const torch::Tensor values = tensor.detach().to(torch::kFloat).contiguous();
  const std::string header = NpyHeader(values.sizes().vec());
  const auto header_length = static_cast<std::uint16_t>(header.size());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(kNpyMagic, kNpyMagicLength);
  const char version[2] = {1, 0};
  out.write(version, 2);
  const char length[2] = {static_cast<char>(header_length & 0xFF), static_cast<char>(header_length >> 8)};
  out.write(length, 2);
  out << header;
  out.write(reinterpret_cast<const char*>(values.data_ptr<float>()),
            static_cast<std::streamsize>(values.numel() * static_cast<std::int64_t>(sizeof(float))));
  out.close();
  if (!out) throw ModelFileError("ExportNpy: cannot write " + file.string());
}

}  // namespace

void ExportNpy(CilNetwork& network, const std::string& folder) {
  // .npy says '<f4'; the values are written from memory as they are.
  if (!IsLittleEndian()) throw ModelFileError("ExportNpy: this machine is not little-endian");
  const fs::path root(folder);
  std::error_code error;
  if (fs::exists(root, error) && !(fs::is_directory(root, error) && fs::is_empty(root, error))) {
    throw ModelFileError("ExportNpy: " + folder + " exists and is not an empty folder; an export never overwrites");
  }
  fs::create_directories(root, error);
  if (error) throw ModelFileError("ExportNpy: cannot create " + folder + ": " + error.message());

  std::vector<std::string> tensors;
  std::vector<std::string> skipped;
  const std::size_t parameter_count = network->parameters().size();
  const auto named = NamedTensors(network);
  for (std::size_t i = 0; i < named.size(); ++i) {
    const auto& [name, tensor] = named[i];
    if (!tensor.is_floating_point()) {
      skipped.push_back(JsonString(name));
      continue;
    }
    const std::string file = name + ".npy";
    WriteNpy(root / file, tensor);
    std::vector<std::string> shape;
    for (const std::int64_t dim : tensor.sizes()) shape.push_back(JsonInteger(dim));
    JsonObject entry;
    entry.Add("name", JsonString(name))
        .Add("file", JsonString(file))
        .Add("shape", JsonArray(shape))
        .Add("kind", JsonString(i < parameter_count ? "parameter" : "buffer"));
    tensors.push_back(entry.Dump(2));
  }
  std::string tensor_list = "[";
  for (std::size_t i = 0; i < tensors.size(); ++i) tensor_list += (i == 0 ? "\n    " : ",\n    ") + tensors[i];
  tensor_list += "\n  ]";
  JsonObject index;
  index.Add("format", JsonString("NumPy .npy 1.0, dtype '<f4' (float32 little-endian), C order, one file per tensor"))
      .Add("model", detail::SideFileObject(network->config()))
      .Add("tensors", tensor_list)
      .Add("skipped", JsonArray(skipped));
  const fs::path index_path = root / kIndexFile;
  std::ofstream out(index_path, std::ios::trunc);
  out << index.Dump() << "\n";
  out.close();
  if (!out) throw ModelFileError("ExportNpy: cannot write " + index_path.string());
}

}  // namespace svr::cil
