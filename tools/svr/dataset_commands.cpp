#include "dataset_commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/config.h"
#include "svr/eval/bag_datasets.h"
#include "svr/eval/dataset_builder.h"

namespace svr::cli {
namespace {

namespace fs = std::filesystem;

std::string FramePath(const std::string& root, const char* variant, std::uint64_t frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "images/%06llu.png", static_cast<unsigned long long>(frame));
  return (fs::path(root) / variant / name).string();
}

// <output>/preview.png: a row per chosen frame, a column per variant. The frames are those
// where no registration and SVR differ most (an agent pasted, registration at work), among
// every 10th; the real column shows the same frame number of its own drives, and enhanced SVR
// its last (background-changed) frames.
void WritePreview(const std::string& root, const std::map<eval::DatasetVariant, eval::VariantCounts>& variants) {
  const auto frames_of = [&](eval::DatasetVariant v) {
    const auto it = variants.find(v);
    return it == variants.end() ? std::uint64_t{0} : it->second.frames;
  };
  const std::uint64_t obstacle_frames = std::max(frames_of(eval::DatasetVariant::kVirtual),
                                                 std::max(frames_of(eval::DatasetVariant::kSvr),
                                                          frames_of(eval::DatasetVariant::kNoRegistration)));
  std::vector<std::pair<double, std::uint64_t>> scored;
  for (std::uint64_t f = 0; f < obstacle_frames; f += 10) {
    double score = 0;
    if (frames_of(eval::DatasetVariant::kSvr) > f && frames_of(eval::DatasetVariant::kNoRegistration) > f) {
      const cv::Mat a = cv::imread(FramePath(root, "svr", f));
      const cv::Mat b = cv::imread(FramePath(root, "no_registration", f));
      if (!a.empty() && a.size() == b.size()) score = cv::norm(a, b, cv::NORM_L1);
    }
    scored.emplace_back(-score, f);
  }
  std::stable_sort(scored.begin(), scored.end());
  constexpr std::size_t kRows = 3;
  if (scored.size() > kRows) scored.resize(kRows);
  std::sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  const std::uint64_t enhanced_frames = frames_of(eval::DatasetVariant::kEnhancedSvr);
  cv::Mat grid;
  for (std::size_t r = 0; r < scored.size(); ++r) {
    const std::uint64_t f = scored[r].second;
    cv::Mat row;
    for (const auto& [variant, counts] : variants) {
      std::uint64_t frame = f;
      if (variant == eval::DatasetVariant::kEnhancedSvr) frame = enhanced_frames - 1 - r;
      cv::Mat image = frame < counts.frames ? cv::imread(FramePath(root, eval::VariantName(variant), frame)) : cv::Mat();
      if (image.empty()) image = cv::Mat::zeros(240, 320, CV_8UC3);
      if (image.size() != cv::Size(320, 240)) cv::resize(image, image, cv::Size(320, 240));
      const std::string label = std::string(eval::VariantName(variant)) + " #" + std::to_string(frame);
      cv::putText(image, label, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
      cv::putText(image, label, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      row = row.empty() ? image : (cv::hconcat(row, image, row), row);
    }
    grid = grid.empty() ? row : (cv::vconcat(grid, row, grid), grid);
  }
  if (grid.empty()) return;
  const std::string path = (fs::path(root) / "preview.png").string();
  if (!cv::imwrite(path, grid)) throw std::runtime_error("cannot write '" + path + "'");
  std::printf("  preview: %s\n", path.c_str());
}

}  // namespace

std::vector<eval::DatasetVariant> VariantsNamed(const std::vector<std::string>& names) {
  std::vector<eval::DatasetVariant> variants;
  for (const std::string& name : names) {
    const auto variant = eval::VariantFromName(name);
    if (!variant) {
      throw std::invalid_argument("unknown variant '" + name + "' (known: real, virtual, no_registration, svr, enhanced_svr)");
    }
    variants.push_back(*variant);
  }
  return variants;
}

void PrintCounts(const std::map<eval::DatasetVariant, eval::VariantCounts>& variants) {
  std::printf("  %-16s %7s %8s %6s %6s %9s  %s\n", "variant", "frames", "follow", "left", "right", "straight",
              "content hash");
  for (const auto& [variant, counts] : variants) {
    std::printf("  %-16s %7llu %8llu %6llu %6llu %9llu  %s\n", eval::VariantName(variant),
                static_cast<unsigned long long>(counts.frames), static_cast<unsigned long long>(counts.per_command[0]),
                static_cast<unsigned long long>(counts.per_command[1]),
                static_cast<unsigned long long>(counts.per_command[2]),
                static_cast<unsigned long long>(counts.per_command[3]), counts.content_hash.c_str());
  }
}

int DatasetBuild(const DatasetBuildCommand& command) {
  eval::DatasetBuildConfig config;
  config.output_dir = command.output;
  config.scenarios = command.scenarios.empty() ? kDefaultDatasetScenarios : command.scenarios;
  config.samples = command.samples;
  config.seed = command.seed;
  config.frame_rate_hz = command.frame_rate_hz;
  config.enhanced_fraction = command.enhanced_fraction;
  config.twin_pose_error.position_std_m = command.pose_error_position_m;
  config.twin_pose_error.yaw_std_deg = command.pose_error_yaw_deg;
  if (!command.steering_noise) config.steering_noise.events_per_s = 0;
  if (!command.stop_and_go) config.stop_and_go.events_per_s = 0;
  config.expert_obeys_lights = command.expert_obeys_lights;
  eval::DatasetBuildReport report;
  try {
    if (!command.variants.empty()) config.variants = VariantsNamed(command.variants);
    report = eval::BuildDatasets(config, [](const eval::EpisodeRecord& e, std::uint64_t done, std::uint64_t total,
                                            double elapsed_s) {
      const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0;
      const double eta_s = rate > 0 ? static_cast<double>(total - std::min(done, total)) / rate : 0;
      std::fprintf(stderr,
                   "svr dataset build: %-10s episode %3llu %-14s seed %llu: %4llu frames in %5.1f s of drive%s  "
                   "| pass %llu/%llu, %.1f frames/s, ETA %.0f s\n",
                   e.pass.c_str(), static_cast<unsigned long long>(e.index), e.scenario.c_str(),
                   static_cast<unsigned long long>(e.seed), static_cast<unsigned long long>(e.frames), e.drive_s,
                   e.collisions > 0 ? " (collided)" : e.road_exits > 0 ? " (left the road)" : "",
                   static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), rate, eta_s);
    });
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr dataset build: %s\n", error.what());
    return 2;
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "svr dataset build: %s\n", error.what());
    return 2;
  }
  std::printf("wrote %s in %.1f s (%zu episodes):\n", command.output.c_str(), report.elapsed_s, report.episodes.size());
  PrintCounts(report.variants);
  WritePreview(command.output, report.variants);
  return 0;
}

int DatasetSynthesize(const DatasetSynthesizeCommand& command) {
  eval::BagSynthesisOptions options;
  options.bag = command.bag;
  options.output_dir = command.output;
  options.max_age_s = command.max_age_s;
  eval::BagSynthesisStats stats;
  try {
    if (!command.variants.empty()) options.variants = VariantsNamed(command.variants);
    if (!command.synthesis_config.empty()) options.synthesis = synthesis::SynthesisNodeConfig::LoadFile(command.synthesis_config);
    stats = eval::SynthesizeBagDatasets(options, [](const eval::BagSynthesisStats& so_far, double fraction) {
      std::uint64_t written = 0;
      for (const auto& [variant, counts] : so_far.variants) written = std::max(written, counts.frames);
      std::fprintf(stderr, "svr dataset synthesize: %5.1f%%  %llu real frames read, %llu written per variant\n",
                   100.0 * fraction, static_cast<unsigned long long>(so_far.real_frames),
                   static_cast<unsigned long long>(written));
    });
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr dataset synthesize: %s\n", error.what());
    return 2;
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "svr dataset synthesize: %s\n", error.what());
    return 2;
  }
  std::printf("wrote %s in %.1f s: %llu real frames, %llu virtual frames, %llu paired (%llu real unpaired)\n",
              command.output.c_str(), stats.elapsed_s, static_cast<unsigned long long>(stats.real_frames),
              static_cast<unsigned long long>(stats.virtual_frames), static_cast<unsigned long long>(stats.pairing.paired),
              static_cast<unsigned long long>(stats.pairing.unpaired_real));
  for (std::size_t i = 0; i < dataset::kSkipReasonCount; ++i) {
    if (stats.unlabelled[i] == 0) continue;
    std::printf("  unlabelled %-22s %llu\n", dataset::SkipReasonName(static_cast<dataset::SkipReason>(i)),
                static_cast<unsigned long long>(stats.unlabelled[i]));
  }
  if (stats.rejected_images > 0) std::printf("  rejected images %llu\n", static_cast<unsigned long long>(stats.rejected_images));
  for (const auto& [variant, failed] : stats.synthesis_failed) {
    if (failed > 0) std::printf("  %s: %llu pairs not composited\n", eval::VariantName(variant), static_cast<unsigned long long>(failed));
  }
  PrintCounts(stats.variants);
  WritePreview(command.output, stats.variants);
  for (const auto& [variant, counts] : stats.variants) {
    if (counts.frames == 0) {
      std::fprintf(stderr, "svr dataset synthesize: no %s frame written\n", eval::VariantName(variant));
      return 1;
    }
  }
  return 0;
}

}  // namespace svr::cli
