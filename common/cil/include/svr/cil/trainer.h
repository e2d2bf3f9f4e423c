#pragma once

// The CIL trainer (`svr train`): the network of svr/cil/network.h trained on a
// TrainingDataset (svr/cil/training_dataset.h) with the loss of svr/cil/loss.h, as
// Codevilla et al. 2018 train it (Adam, lr 2e-4, beta1 0.7, beta2 0.85, batch 120), with
// coiltraine's command-balanced batches and a learning-rate drop on a validation plateau.
// No torch in this header (the implementation includes it).
//
// One run, Train():
//   1. split the samples into train and validation by blocks of frames (SplitByBlocks);
//   2. seed torch (torch::manual_seed) and the sampler's std::mt19937_64 with `seed`, build
//      the network and Adam; with `resume`, load OUTPUT/checkpoint.pt instead;
//   3. per iteration: draw a balanced batch (BalancedBatch: batch_size / K samples of each of
//      the K commands the training samples have, uniformly with replacement), augment each
//      image (svr/cil/augmentation.h), one Adam step on the loss;
//   4. every validate_every iterations and at the last: the loss over all validation samples
//      (eval mode, no augmentation); when it has not improved on the best for lr_patience
//      evaluations in a row, lr x= lr_drop_factor and the count starts over;
//   5. every checkpoint_every iterations, at the last, and when asked to stop: write
//      OUTPUT/checkpoint.pt (weights and batch-norm statistics, Adam's state, iteration,
//      learning rate, plateau state, both generators' states);
//   6. at the last iteration: OUTPUT/model.pt and its side file with the training section
//      (svr/cil/model_io.h, svr/cil/side_file.h); whenever the validation loss reaches a new
//      best, also OUTPUT/best_model.pt.
// On one thread (threads: 1) a run is bit-reproducible for a seed, and a run stopped and
// resumed ends with the same weights as one that was not (everything the next step depends
// on is in the checkpoint). With more threads torch's reductions may be ordered differently.
//
// YAML (every section and key optional; unknown keys rejected):
//   network:  ...                     # svr/cil/network_config.h
//   loss:     ...                     # svr/cil/network_config.h
//   training:
//     batch_size: 120                 # CIL
//     learning_rate: 0.0002           # CIL, Adam
//     adam_beta1: 0.7                 # CIL
//     adam_beta2: 0.85                # CIL
//     iterations: 10000               # optimisation steps; or
//     epochs: 5                       #   instead: ceil(epochs x training samples / batch_size)
//     validation_fraction: 0.1        # [0, 0.9]; 0: no validation, no plateau drops
//     validation_block_frames: 100    # split block, frames (6.7 s of the 15 Hz camera)
//     validate_every: 500             # iterations
//     checkpoint_every: 1000          # iterations
//     progress_every: 50              # iterations per progress line
//     lr_drop_factor: 0.5
//     lr_patience: 3                  # evaluations without a new best before a drop
//     seed: 1
//     threads: 1                      # torch::set_num_threads
//     augmentation: ...               # svr/cil/augmentation.h

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "svr/base/config.h"
#include "svr/cil/augmentation.h"
#include "svr/cil/command.h"
#include "svr/cil/network_config.h"
#include "svr/cil/side_file.h"
#include "svr/cil/training_dataset.h"

namespace svr::cil {

struct TrainingConfig {
  int batch_size = 120;                ///< [1, 4096]
  double learning_rate = 2e-4;         ///< (0, 1]
  double adam_beta1 = 0.7;             ///< [0, 1)
  double adam_beta2 = 0.85;            ///< [0, 1)
  std::int64_t iterations = 10000;     ///< >= 1; ignored when epochs is set
  std::optional<double> epochs;        ///< (0, 10000]
  double validation_fraction = 0.1;    ///< [0, 0.9]
  int validation_block_frames = 100;   ///< >= 1
  std::int64_t validate_every = 500;   ///< >= 1
  std::int64_t checkpoint_every = 1000;  ///< >= 1
  std::int64_t progress_every = 50;    ///< >= 1
  double lr_drop_factor = 0.5;         ///< (0, 1]; 1 never drops
  int lr_patience = 3;                 ///< >= 1
  std::int64_t seed = 1;               ///< >= 0
  int threads = 1;                     ///< [1, 256]
  AugmentationConfig augmentation;

  /// Reads @p node's keys (see the file comment); absent keys keep the defaults above.
  /// @throws svr::ConfigError naming file, key and line for a wrong type or range, or for
  ///   both iterations and epochs given.
  static TrainingConfig FromConfig(const ConfigNode& node);

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;

  /// The iterations of a run on @p training_samples samples: iterations, or from epochs.
  std::int64_t TotalIterations(std::size_t training_samples) const;
};

/// Everything a training run is configured by.
struct TrainerConfig {
  NetworkConfig network;
  LossConfig loss;
  TrainingConfig training;

  /// Reads the sections network, loss and training of @p root (each optional) and rejects
  /// unknown keys anywhere in the tree.
  /// @throws svr::ConfigError naming file, key and line.
  static TrainerConfig FromConfig(const ConfigNode& root);
  /// FromConfig of the YAML file at @p path. @throws svr::ConfigError.
  static TrainerConfig LoadFile(const std::string& path);

  /// @throws std::invalid_argument as the sections' Validate().
  void Validate() const;
};

/// The sampler of step 3: which samples one batch takes.
/// Not thread-safe.
class BalancedSampler {
 public:
  /// @p commands[i] is the command of training sample @p indices[i].
  /// @throws std::invalid_argument for no indices or sizes that differ.
  BalancedSampler(const std::vector<std::size_t>& indices, const std::vector<Command>& commands);

  /// @p batch_size sample indices: batch_size / K of each of the K commands present, drawn
  /// uniformly with replacement from that command's samples; the batch_size mod K left over go
  /// to commands in turn, starting at command (@p iteration mod K), so that over K iterations
  /// every command gets the same count. Grouped by command, in branch order.
  std::vector<std::size_t> Draw(int batch_size, std::int64_t iteration, std::mt19937_64& rng) const;

  /// The commands present, in branch order.
  std::vector<Command> commands() const;

 private:
  std::vector<std::vector<std::size_t>> by_command_;  ///< only the non-empty, in branch order
  std::vector<Command> commands_;
};

/// Loss of one batch or of the validation set, unweighted per action (svr/cil/loss.h).
struct LossReport {
  double total = 0;
  double steer = 0;
  double throttle = 0;
  double brake = 0;
  double speed = 0;
};

/// One progress line's worth.
struct TrainingProgress {
  std::int64_t iteration = 0;          ///< steps done
  std::int64_t total_iterations = 0;
  double epoch = 0;                    ///< training samples drawn / training samples
  LossReport train;                    ///< mean over the iterations since the last report
  std::optional<LossReport> validation;  ///< when this iteration validated
  bool best = false;                   ///< the validation loss is a new best
  bool learning_rate_dropped = false;
  double learning_rate = 0;
  double samples_per_s = 0;            ///< training samples per wall-clock second since the last report
  double eta_s = 0;                    ///< remaining iterations x mean time per iteration so far
  bool checkpointed = false;
};

struct TrainOptions {
  std::string output_dir;  ///< created if missing
  /// Continue from output_dir/checkpoint.pt. The network, loss and training configuration
  /// (but iterations / epochs, threads, progress_every and checkpoint_every) and the
  /// datasets' content hashes must equal the checkpoint's.
  bool resume = false;
  /// Called after every progress_every iterations, each validation, each checkpoint and the
  /// last iteration.
  std::function<void(const TrainingProgress&)> progress;
  /// Polled after every iteration: true writes a checkpoint and returns (finished = false).
  std::function<bool()> stop_requested;
};

struct TrainResult {
  bool finished = false;     ///< false when stopped early (resume to continue)
  std::int64_t iterations = 0;
  std::int64_t start_iteration = 0;  ///< 0, or the checkpoint's with resume
  std::size_t train_samples = 0;
  std::size_t validation_samples = 0;
  std::optional<double> validation_loss;       ///< at the last evaluation
  std::optional<double> best_validation_loss;
  double learning_rate = 0;  ///< at the end
  std::string model_path;    ///< output_dir/model.pt when finished
  std::string checkpoint_path;
};

/// output_dir/model.pt, output_dir/checkpoint.pt, output_dir/best_model.pt.
std::string ModelPath(const std::string& output_dir);
std::string CheckpointPath(const std::string& output_dir);
std::string BestModelPath(const std::string& output_dir);

/// Trains as the file comment says. Sets torch's thread count (process-wide) to
/// config.training.threads.
/// @throws std::invalid_argument for an invalid @p config, for an output_dir that holds a
///   model or a checkpoint when not resuming (an earlier run would be overwritten), for resume
///   without a checkpoint or with one of another configuration or dataset (naming what
///   differs), and as SplitByBlocks.
/// @throws ModelFileError (svr/cil/model_io.h) when a file cannot be written or read.
TrainResult Train(const TrainerConfig& config, const TrainingDataset& dataset, const TrainOptions& options);

/// The side file's training section of a run (git commit from the build).
TrainingInfo MakeTrainingInfo(const TrainerConfig& config, const TrainingDataset& dataset, std::int64_t iterations,
                              const std::optional<double>& validation_loss);

}  // namespace svr::cil
