#include "dataset_manifest.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace svr::eval {

void CountRow(VariantCounts& counts, const dataset::DatasetRow& row) {
  ++counts.frames;
  ++counts.per_command.at(std::min<std::size_t>(row.command, 3));
  ++counts.per_scenario[row.scenario ? row.scenario->name : std::string()];
}

void EmitCounts(YAML::Emitter& out, const VariantCounts& counts) {
  out << YAML::Key << "frames" << YAML::Value << counts.frames;
  out << YAML::Key << "per_command" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (int c = 0; c < 4; ++c) {
    out << YAML::Key << dataset::CommandName(static_cast<std::uint8_t>(c)) << YAML::Value << counts.per_command[c];
  }
  out << YAML::EndMap;
  out << YAML::Key << "per_scenario" << YAML::Value << YAML::Flow << counts.per_scenario;
  out << YAML::Key << "content_hash" << YAML::Value << counts.content_hash;
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* file = std::fopen(tmp.c_str(), "wbe");
  if (file == nullptr) throw std::runtime_error("cannot create '" + tmp + "'");
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  if (std::fclose(file) != 0 || !written) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + tmp + "' (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace svr::eval
