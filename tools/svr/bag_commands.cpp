#include "bag_commands.h"

#include <algorithm>
#include <cstdio>

#include "svr/recorder/bag_reader.h"

namespace svr::cli {
namespace {

std::string Bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int unit = 0;
  while (bytes >= 1024 && unit < 4) {
    bytes /= 1024;
    ++unit;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f %s", bytes, units[unit]);
  return text;
}

void PrintInfo(const recorder::BagInfo& info) {
  const double duration_s = static_cast<double>(info.duration_ns) * 1e-9;
  std::printf("Files:             %zu\n", info.files.size());
  for (const auto& file : info.files) {
    std::printf("                   %s (%llu messages)\n", file.relative_path.c_str(),
                static_cast<unsigned long long>(file.message_count));
  }
  std::printf("Bag size:          %s\n", Bytes(static_cast<double>(info.size_bytes)).c_str());
  std::printf("Storage id:        %s\n", info.storage_identifier.c_str());
  std::printf("Duration:          %.3f s\n", duration_s);
  std::printf("Start:             %lld.%09lld s since the epoch\n",
              static_cast<long long>(info.starting_time_ns / 1'000'000'000LL),
              static_cast<long long>(info.starting_time_ns % 1'000'000'000LL));
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(info.message_count));
  std::printf("Topics:\n");
  std::size_t width = 5;
  for (const auto& [topic, count] : info.topics) width = std::max(width, topic.name.size());
  for (const auto& [topic, count] : info.topics) {
    const double rate = duration_s > 0 ? static_cast<double>(count) / duration_s : 0.0;
    std::printf("  %-*s  %-32s  %8llu msgs  %8.2f Hz  %s\n", static_cast<int>(width), topic.name.c_str(),
                topic.type.c_str(), static_cast<unsigned long long>(count), rate, topic.serialization_format.c_str());
  }
}

}  // namespace

int BagInfo(const std::string& path) {
  recorder::BagReader reader(path);
  PrintInfo(reader.Info());
  return 0;
}

int BagReindex(const std::string& path) {
  const recorder::BagInfo info = recorder::Reindex(path);
  std::printf("rebuilt %s/metadata.yaml\n", path.c_str());
  PrintInfo(info);
  return 0;
}

}  // namespace svr::cli
