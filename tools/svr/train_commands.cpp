#include "train_commands.h"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "svr/base/config.h"
#include "svr/base/shutdown.h"
#include "svr/cil/model_io.h"
#include "svr/cil/trainer.h"
#include "svr/cil/training_dataset.h"

namespace svr::cli {

namespace {

namespace fs = std::filesystem;

/// Exit code for a run stopped by SIGINT / SIGTERM, as a shell reports a SIGINT.
constexpr int kStoppedExitCode = 130;
constexpr double kBytesPerMegabyte = 1e6;

/// "1:02:03" for @p seconds.
std::string Duration(double seconds) {
  const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  char text[32];
  std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  return text;
}

void PrintProgress(const cil::TrainingProgress& p) {
  std::printf("iter %" PRId64 "/%" PRId64 " epoch %.2f loss %.5f (steer %.5f throttle %.5f brake %.5f speed %.5f)",
              p.iteration, p.total_iterations, p.epoch, p.train.total, p.train.steer, p.train.throttle, p.train.brake,
              p.train.speed);
  if (p.validation) {
    std::printf(" val %.5f%s (steer %.5f throttle %.5f brake %.5f speed %.5f)", p.validation->total, p.best ? "*" : "",
                p.validation->steer, p.validation->throttle, p.validation->brake, p.validation->speed);
  }
  std::printf(" lr %.3g%s %.1f samples/s ETA %s%s\n", p.learning_rate, p.learning_rate_dropped ? " (dropped)" : "",
              p.samples_per_s, Duration(p.eta_s).c_str(), p.checkpointed ? " [checkpoint]" : "");
  std::fflush(stdout);
}

/// The configuration of the run: the file (or the defaults) with the command line's overrides.
cil::TrainerConfig ConfigOf(const TrainCommand& command) {
  cil::TrainerConfig config = command.config.empty() ? cil::TrainerConfig{} : cil::TrainerConfig::LoadFile(command.config);
  if (command.iterations) {
    config.training.iterations = *command.iterations;
    config.training.epochs.reset();
  }
  if (command.width_multiplier) config.network.width_multiplier = *command.width_multiplier;
  if (command.seed) config.training.seed = *command.seed;
  if (command.threads) config.training.threads = *command.threads;
  config.Validate();
  return config;
}

/// The checks Train() makes on the output folder, before the minutes of loading the datasets.
void CheckOutput(const TrainCommand& command) {
  std::error_code error;
  if (command.resume) {
    if (!fs::is_regular_file(cil::CheckpointPath(command.output), error)) {
      throw std::invalid_argument("--resume: " + cil::CheckpointPath(command.output) + " does not exist");
    }
  } else {
    for (const std::string& path : {cil::ModelPath(command.output), cil::CheckpointPath(command.output)}) {
      if (fs::exists(path, error)) {
        throw std::invalid_argument(path + " exists: the output folder holds an earlier run; resume it with --resume or choose another folder");
      }
    }
  }
  if (!command.export_npy.empty() && fs::exists(command.export_npy, error) &&
      !(fs::is_directory(command.export_npy, error) && fs::is_empty(command.export_npy, error))) {
    throw std::invalid_argument("--export-npy " + command.export_npy + " exists and is not an empty folder");
  }
}

}  // namespace

int Train(const TrainCommand& command, ShutdownSignal& shutdown) {
  cil::TrainerConfig config;
  cil::TrainingDataset dataset;
  double load_s = 0;
  // What the caller has to fix exits 2 before any file is written: configuration, options,
  // the output folder, the datasets.
  try {
    config = ConfigOf(command);
    CheckOutput(command);
    std::fprintf(stderr, "svr train: loading %zu dataset folder(s)\n", command.data.size());
    const auto load_start = std::chrono::steady_clock::now();
    dataset = cil::LoadTrainingDatasets(command.data, [](const cil::DatasetFolder& folder) {
      std::fprintf(stderr, "svr train: %s: %zu frames (follow_lane %zu, left %zu, right %zu, straight %zu), %s\n",
                   folder.path.c_str(), folder.samples, folder.per_command[0], folder.per_command[1],
                   folder.per_command[2], folder.per_command[3], folder.content_hash.c_str());
    });
    load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
  } catch (const cil::DatasetError& error) {
    std::fprintf(stderr, "svr train: %s\n", error.what());
    return 2;
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "svr train: %s\n", error.what());
    return 2;
  } catch (const std::invalid_argument& error) {
    std::fprintf(stderr, "svr train: %s\n", error.what());
    return 2;
  }
  for (const std::string& warning : dataset.warnings) std::fprintf(stderr, "svr train: warning: %s\n", warning.c_str());
  std::fprintf(stderr, "svr train: %zu frames in memory, %.1f MB of 88 x 200 RGB crops, loaded in %.2f s\n",
               dataset.samples.size(), static_cast<double>(dataset.ImageBytes()) / kBytesPerMegabyte, load_s);

  cil::TrainOptions options;
  options.output_dir = command.output;
  options.resume = command.resume;
  options.progress = PrintProgress;
  options.stop_requested = [&shutdown] { return shutdown.Requested(); };
  cil::TrainResult result;
  try {
    std::printf("network width %g (%s), batch %d, lr %g, seed %" PRId64 ", %d thread(s)%s\n",
                config.network.width_multiplier, config.network.width_multiplier == 1.0 ? "CIL's" : "reduced",
                config.training.batch_size, config.training.learning_rate, config.training.seed,
                config.training.threads, command.resume ? ", resuming" : "");
    std::fflush(stdout);
    result = cil::Train(config, dataset, options);
  } catch (const std::invalid_argument& error) {
    // A resume that does not fit the checkpoint, a split that leaves nothing to validate.
    std::fprintf(stderr, "svr train: %s\n", error.what());
    return 2;
  }
  std::printf("%zu training and %zu validation frames (blocks of %d)\n", result.train_samples,
              result.validation_samples, config.training.validation_block_frames);
  if (!result.finished) {
    std::printf("stopped at iteration %" PRId64 ": %s written; continue with --resume\n", result.iterations,
                result.checkpoint_path.c_str());
    return kStoppedExitCode;
  }
  std::printf("wrote %s after %" PRId64 " iterations", result.model_path.c_str(), result.iterations);
  if (result.validation_loss) std::printf(", validation loss %.5f", *result.validation_loss);
  if (result.best_validation_loss) {
    std::printf(" (best %.5f: %s)", *result.best_validation_loss, cil::BestModelPath(command.output).c_str());
  }
  std::printf("\n");
  if (!command.export_npy.empty()) {
    cil::CilNetwork network = cil::LoadModel(result.model_path);
    cil::ExportNpy(network, command.export_npy);
    std::printf("exported the weights as .npy to %s\n", command.export_npy.c_str());
  }
  return 0;
}

}  // namespace svr::cli
