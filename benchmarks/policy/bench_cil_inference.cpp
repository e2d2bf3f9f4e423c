// svr_bench_cil_inference: per-frame time of the CIL network driving on one thread, full
// (width 1) and reduced (width 0.25). A frame is CilInference::Decide: crop and resize of a
// 320 x 240 RGB image, the forward pass in eval mode without autograd, the command's branch
// and CIL's post-processing. Prints markdown; with --write-docs <file> it replaces the section
// "## CIL inference" of that file and keeps every other section.
//
// The networks carry torch's seeded default initialisation, saved and loaded back through
// SaveModel / CilInference as a trained model would be: the time of a dense forward pass
// does not depend on the weights' values.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "svr/base/cli.h"
#include "docs_section.h"
#include "latency.h"
#include "machine.h"
#include "svr/cil/inference.h"
#include "svr/cil/input.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"

namespace {

namespace cil = svr::cil;
using Clock = std::chrono::steady_clock;

constexpr const char* kSectionHeading = "## CIL inference";
// Targets from the learned-policy issue: the full network within a 30 Hz frame, the reduced
// one leaving most of the frame to the rest of the loop.
constexpr double kFullTargetMs = 33.0;
constexpr double kReducedTargetMs = 5.0;
/// Distinct camera images the frames cycle through (random pixels, seeded).
constexpr int kDistinctImages = 8;

struct Stats {
  double median = 0;
  double p90 = 0;
  double p99 = 0;
};

/// Nearest-rank percentiles.
Stats Summarise(const std::vector<double>& ms) {
  const auto at = [&](double q) { return svr::bench::Percentile(ms, q); };
  return {at(0.5), at(0.9), at(0.99)};
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string WithThousands(std::int64_t value) {
  std::string digits = std::to_string(value);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<std::size_t>(i), " ");
  return digits;
}

std::vector<cv::Mat> CameraImages() {
  cv::RNG rng(17);
  std::vector<cv::Mat> images;
  for (int i = 0; i < kDistinctImages; ++i) {
    cv::Mat image(cil::kCameraHeight, cil::kCameraWidth, CV_8UC3);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    images.push_back(image);
  }
  return images;
}

/// CPU time of the calling thread, ms. With one torch thread the forward pass runs on the
/// caller, so this is the frame's compute whatever else the shared machine runs.
double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

struct Row {
  std::string label;
  double width_multiplier = 0;
  std::int64_t parameters = 0;
  Stats wall;
  Stats cpu;
  double target_ms = 0;
};

Row Measure(const std::string& label, double width_multiplier, double target_ms, int warmup, int frames,
            const std::vector<cv::Mat>& images, const std::filesystem::path& scratch) {
  cil::NetworkConfig config;
  config.width_multiplier = width_multiplier;
  torch::manual_seed(1);
  cil::CilNetwork network(config);
  const std::string model = (scratch / (label + ".pt")).string();
  cil::SaveModel(network, model);
  cil::CilInference inference(model);  // one thread (InferenceConfig::threads)
  const cil::Command commands[] = {cil::Command::kFollowLane, cil::Command::kLeft, cil::Command::kRight,
                                   cil::Command::kStraight};
  std::vector<double> wall_ms;
  std::vector<double> cpu_ms;
  for (int i = 0; i < warmup + frames; ++i) {
    const cv::Mat& image = images[static_cast<std::size_t>(i % kDistinctImages)];
    const double cpu0 = ThreadCpuMs();
    const auto t0 = Clock::now();
    inference.Decide(image, 0.5, commands[i % 4]);
    const double wall = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double cpu = ThreadCpuMs() - cpu0;
    if (i < warmup) continue;
    wall_ms.push_back(wall);
    cpu_ms.push_back(cpu);
  }
  return {label, width_multiplier, cil::ParameterCount(network), Summarise(wall_ms), Summarise(cpu_ms), target_ms};
}

Stats MeasureInput(int frames, const std::vector<cv::Mat>& images) {
  std::vector<float> chw(cil::kInputFloatCount);
  std::vector<double> ms;
  for (int i = 0; i < frames; ++i) {
    const auto t0 = Clock::now();
    cil::ToChwUnitFloat(cil::CropAndResize(images[static_cast<std::size_t>(i % kDistinctImages)]), chw.data());
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return Summarise(ms);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_cil_inference: per-frame time of the CIL network on one thread"};
  std::string docs;
  int frames = 200;
  int warmup = 20;
  app.add_option("--write-docs", docs, "replace the '## CIL inference' section of this file");
  app.add_option("--frames", frames, "timed frames per network")->check(CLI::PositiveNumber);
  app.add_option("--warmup", warmup, "untimed frames before them")->check(CLI::NonNegativeNumber);
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  if (!docs.empty()) svr::bench::CheckDocsWritable(docs);

  const std::string command = svr::bench::CommandLine(argc, argv);
  const std::string load_average = svr::bench::LoadAverage1Min();
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("svr_bench_cil_" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  const std::vector<cv::Mat> images = CameraImages();
  std::vector<Row> rows;
  rows.push_back(Measure("full", 1.0, kFullTargetMs, warmup, frames, images, scratch));
  rows.push_back(Measure("reduced", 0.25, kReducedTargetMs, warmup, frames, images, scratch));
  const Stats input = MeasureInput(frames, images);
  std::filesystem::remove_all(scratch);

  std::ostringstream out;
  out << kSectionHeading << "\n\n"
      << "Per-frame time of the CIL network driving (`common/cil`, Debian's libtorch 1.13 on the CPU, one "
         "thread): `CilInference::Decide` = crop and resize of a 320 x 240 RGB "
         "image to 200 x 88, the forward pass in eval mode without autograd (all four command "
         "branches and the speed branch), the command's branch and CIL's post-processing. Wall-clock "
         "per call, nearest-rank percentiles of "
      << frames << " frames after " << warmup
      << " warm-up frames, cycling through 8 random images and the four commands; weights are "
         "torch's seeded initialisation, saved and loaded as a trained model would be.\n\n"
      << "Command: `" << command << "` (from the repository root) on " << svr::bench::UtcMinuteNow() << ", `nproc` = "
      << std::thread::hardware_concurrency() << " (" << svr::bench::CpuModel() << "), shared machine.\n\n"
      << "| network | width multiplier | parameters | median ms | p90 ms | p99 ms | CPU median ms | CPU p99 ms | "
         "target (median) |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : rows) {
    out << "| " << row.label << " | " << row.width_multiplier << " | " << WithThousands(row.parameters) << " | "
        << Fixed(row.wall.median, 2) << " | " << Fixed(row.wall.p90, 2) << " | " << Fixed(row.wall.p99, 2) << " | "
        << Fixed(row.cpu.median, 2) << " | " << Fixed(row.cpu.p99, 2) << " | <= " << row.target_ms
        << " ms: " << (row.wall.median <= row.target_ms ? "met" : "**missed**") << " |\n";
  }
  out << "| input only (`CropAndResize` + `ToChwUnitFloat`) | – | – | " << Fixed(input.median, 3) << " | "
      << Fixed(input.p90, 3) << " | " << Fixed(input.p99, 3) << " | – | – | – |\n\n"
      << "Median, p90 and p99 are wall-clock, what the control loop waits; CPU is the calling thread's CPU "
         "time (`CLOCK_THREAD_CPUTIME_ID`; with one torch thread the forward pass runs on the caller), what "
         "the frame costs when the machine is busy with other work. The target is met or missed on the "
         "wall-clock median; load average when the run started: "
      << load_average << ".\n";
  const std::string section = out.str();
  std::cout << section;
  if (!docs.empty()) {
    svr::bench::WriteDocsSection(docs, section);
    std::cout << "\nwrote section '" << kSectionHeading << "' of " << docs << "\n";
  }
  return 0;
}
