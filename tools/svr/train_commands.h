// `svr train`: the CIL network trained on dataset folders (common/cil, svr/cil/trainer.h).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace svr {
class ShutdownSignal;
}

namespace svr::cli {

struct TrainCommand {
  std::vector<std::string> data;  ///< dataset folders (svr bag export), at least one
  std::string output;             ///< output folder: checkpoint.pt, model.pt (+ .json), best_model.pt
  std::string config;             ///< YAML (deploy/config/train.yaml); "" = the built-in defaults (CIL's)
  // Overrides of the config's values when given.
  std::optional<std::int64_t> iterations;  ///< also replaces training.epochs
  std::optional<double> width_multiplier;
  std::optional<std::int64_t> seed;
  std::optional<int> threads;
  bool resume = false;     ///< continue output/checkpoint.pt
  std::string export_npy;  ///< "" = none; else a new folder for ExportNpy of the final model
};

/// Loads the datasets (progress on stderr), trains with a progress line per
/// training.progress_every iterations on stdout, writes the model. SIGINT / SIGTERM write a
/// checkpoint and stop.
/// @return 0 when the model was written; 2 for a bad configuration, option or dataset, an
///   output folder that holds an earlier run without --resume, or --resume that does not fit
///   the checkpoint; 130 when stopped by a signal (resume with --resume); 1 for other errors
///   (a file that cannot be written).
int Train(const TrainCommand& command, ShutdownSignal& shutdown);

}  // namespace svr::cli
