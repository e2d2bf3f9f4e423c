#include "svr/cil/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "svr/cil/input.h"
#include "svr/cil/loss.h"
#include "svr/cil/model_io.h"
#include "svr/cil/network.h"

#ifndef SVR_GIT_COMMIT
#define SVR_GIT_COMMIT ""
#endif

namespace svr::cil {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kMaxBatchSize = 4096;
constexpr double kMaxEpochs = 10000.0;
constexpr double kMaxValidationFraction = 0.9;
constexpr int kMaxThreads = 256;
/// Validation samples per forward pass: bounds the memory of evaluation (a batch of 256 of the
/// full network's first conv output is 256 x 32 x 42 x 98 floats, 135 MB).
constexpr std::size_t kValidationBatch = 256;
constexpr const char* kCheckpointFormat = "svr_cil_checkpoint 1";

void Require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("TrainingConfig: " + message);
}

std::string Number(double value) {
  std::ostringstream out;
  out << std::setprecision(17) << value;
  return out.str();
}

/// The settings a resumed run must share with the checkpoint's, one "key=value" a line: all
/// that changes what the next step computes (so not iterations, threads or how often it
/// reports or checkpoints), and the data.
std::string Fingerprint(const TrainerConfig& c, const TrainingDataset& dataset) {
  const NetworkConfig& n = c.network;
  const LossConfig& l = c.loss;
  const TrainingConfig& t = c.training;
  const AugmentationConfig& a = t.augmentation;
  std::ostringstream out;
  out << "network.width_multiplier=" << Number(n.width_multiplier) << "\n"
      << "network.dropout=" << Number(n.conv_dropout) << "," << Number(n.image_fc_dropout) << ","
      << Number(n.speed_fc_dropout) << "," << Number(n.join_fc_dropout) << "," << Number(n.branch_fc1_dropout) << ","
      << Number(n.branch_fc2_dropout) << "\n"
      << "network.speed_scale_mps=" << Number(n.speed_scale_mps) << "\n"
      << "loss=" << ToString(l.norm) << "," << Number(l.steer_weight) << "," << Number(l.throttle_weight) << ","
      << Number(l.brake_weight) << "," << Number(l.branch_weight) << "," << Number(l.speed_weight) << "\n"
      << "training.batch_size=" << t.batch_size << "\n"
      << "training.adam=" << Number(t.learning_rate) << "," << Number(t.adam_beta1) << "," << Number(t.adam_beta2) << "\n"
      << "training.validation=" << Number(t.validation_fraction) << "," << t.validation_block_frames << ","
      << t.validate_every << "\n"
      << "training.lr_drop=" << Number(t.lr_drop_factor) << "," << t.lr_patience << "\n"
      << "training.seed=" << t.seed << "\n"
      << "training.augmentation=" << a.enabled << "," << Number(a.colour_probability) << ","
      << Number(a.colour_min_gain) << "," << Number(a.colour_max_gain) << "," << Number(a.brightness_probability)
      << "," << Number(a.brightness_max_delta) << "," << Number(a.contrast_probability) << ","
      << Number(a.contrast_min_factor) << "," << Number(a.contrast_max_factor) << "," << Number(a.blur_probability)
      << "," << Number(a.blur_max_sigma_px) << "," << Number(a.noise_probability) << "," << Number(a.noise_max_sigma)
      << "," << Number(a.dropout_probability) << "," << a.dropout_max_rectangles << ","
      << Number(a.dropout_max_size) << "\n";
  for (const DatasetFolder& folder : dataset.folders) {
    out << "dataset=" << folder.path << " " << folder.content_hash << " " << folder.samples << "\n";
  }
  return out.str();
}

/// The first line where @p a and @p b differ, as "'<a's>' in the checkpoint, '<b's>' now".
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream in_a(a);
  std::istringstream in_b(b);
  std::string line_a;
  std::string line_b;
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(in_a, line_a));
    const bool more_b = static_cast<bool>(std::getline(in_b, line_b));
    if (!more_a && !more_b) return "";
    if (!more_a) line_a = "(nothing)";
    if (!more_b) line_b = "(nothing)";
    if (line_a != line_b || !more_a || !more_b) return "'" + line_a + "' in the checkpoint, '" + line_b + "' now";
  }
}

void SetLearningRate(torch::optim::Adam& adam, double learning_rate) {
  for (auto& group : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(learning_rate);
}

/// Everything besides weights and Adam's moments that the next step depends on.
struct RunState {
  std::int64_t iteration = 0;
  double learning_rate = 0;
  double best_validation_loss = std::numeric_limits<double>::infinity();
  std::int64_t evaluations_since_best = 0;
  std::optional<double> last_validation_loss;
};

struct Batch {
  torch::Tensor image;
  torch::Tensor speed;
  torch::Tensor branch;
  torch::Tensor actions;
};

/// The batch of @p indices; each image augmented from @p rng when @p augment is given.
Batch MakeBatch(const TrainingDataset& dataset, const std::vector<std::size_t>& indices, const NetworkConfig& network,
                const AugmentationConfig* augment, std::mt19937_64* rng) {
  const auto size = static_cast<std::int64_t>(indices.size());
  Batch batch;
  batch.image = torch::empty({size, kInputChannels, kInputHeight, kInputWidth}, torch::kFloat);
  batch.speed = torch::empty({size, 1}, torch::kFloat);
  batch.actions = torch::empty({size, kActionCount}, torch::kFloat);
  batch.branch = torch::empty({size}, torch::kLong);
  float* image = batch.image.data_ptr<float>();
  auto speed = batch.speed.accessor<float, 2>();
  auto actions = batch.actions.accessor<float, 2>();
  auto branch = batch.branch.accessor<std::int64_t, 1>();
  for (std::int64_t b = 0; b < size; ++b) {
    const TrainingSample& sample = dataset.samples[indices[static_cast<std::size_t>(b)]];
    if (augment != nullptr) {
      ToChwUnitFloat(Augment(sample.image, *augment, *rng), image + b * kInputFloatCount);
    } else {
      ToChwUnitFloat(sample.image, image + b * kInputFloatCount);
    }
    speed[b][0] = static_cast<float>(sample.speed_mps / network.speed_scale_mps);
    actions[b][kSteer] = sample.steer;
    actions[b][kThrottle] = sample.throttle;
    actions[b][kBrake] = sample.brake;
    branch[b] = BranchIndex(sample.command);
  }
  return batch;
}

LossReport Report(const LossTerms& terms) {
  return {terms.total.detach().item<double>(), terms.steer, terms.throttle, terms.brake, terms.speed};
}

void Accumulate(LossReport& sum, const LossReport& add, double weight) {
  sum.total += add.total * weight;
  sum.steer += add.steer * weight;
  sum.throttle += add.throttle * weight;
  sum.brake += add.brake * weight;
  sum.speed += add.speed * weight;
}

LossReport Scaled(const LossReport& sum, double factor) {
  LossReport out = sum;
  out.total *= factor;
  out.steer *= factor;
  out.throttle *= factor;
  out.brake *= factor;
  out.speed *= factor;
  return out;
}

/// The loss over every validation sample, weighted by sample (not balanced by command: it
/// estimates the error on data distributed as recorded). Eval mode: dropout off, batch norm
/// on its running statistics, so it draws nothing from torch's generator.
LossReport Validate(CilNetwork& network, const TrainingDataset& dataset, const std::vector<std::size_t>& validation,
                    const LossConfig& loss) {
  torch::NoGradGuard no_grad;
  network->eval();
  LossReport sum;
  for (std::size_t begin = 0; begin < validation.size(); begin += kValidationBatch) {
    const std::size_t end = std::min(validation.size(), begin + kValidationBatch);
    const std::vector<std::size_t> indices(validation.begin() + static_cast<std::ptrdiff_t>(begin),
                                           validation.begin() + static_cast<std::ptrdiff_t>(end));
    const Batch batch = MakeBatch(dataset, indices, network->config(), nullptr, nullptr);
    const CilOutput output = network->forward(batch.image, batch.speed);
    Accumulate(sum, Report(ComputeLoss(output, batch.branch, batch.actions, batch.speed, loss)),
               static_cast<double>(indices.size()));
  }
  network->train();
  return Scaled(sum, 1.0 / static_cast<double>(validation.size()));
}

void SaveCheckpoint(const std::string& path, CilNetwork& network, torch::optim::Adam& adam, const RunState& state,
                    const std::mt19937_64& rng, const std::string& fingerprint) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kCheckpointFormat)));
  archive.write("fingerprint", c10::IValue(fingerprint));
  torch::serialize::OutputArchive model;
  network->save(model);
  archive.write("model", model);
  torch::serialize::OutputArchive optimizer;
  adam.save(optimizer);
  archive.write("optimizer", optimizer);
  archive.write("iteration", c10::IValue(state.iteration));
  archive.write("learning_rate", c10::IValue(state.learning_rate));
  archive.write("best_validation_loss", c10::IValue(state.best_validation_loss));
  archive.write("evaluations_since_best", c10::IValue(state.evaluations_since_best));
  archive.write("has_last_validation_loss", c10::IValue(state.last_validation_loss.has_value()));
  archive.write("last_validation_loss", c10::IValue(state.last_validation_loss.value_or(0.0)));
  std::ostringstream rng_text;
  rng_text << rng;
  archive.write("sampler_rng", c10::IValue(rng_text.str()));
  at::Generator generator = at::detail::getDefaultCPUGenerator();
  torch::Tensor generator_state;
  {
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator_state = generator.get_state();
  }
  archive.write("torch_rng", generator_state, /*is_buffer=*/true);
  // Written beside and renamed over: a crash while writing leaves the previous checkpoint.
  const std::string temporary = path + ".tmp";
  try {
    archive.save_to(temporary);
  } catch (const c10::Error& error) {
    throw ModelFileError("Train: cannot write checkpoint " + temporary + ": " + error.what_without_backtrace());
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) throw ModelFileError("Train: cannot rename " + temporary + " to " + path + ": " + error.message());
}

void LoadCheckpoint(const std::string& path, CilNetwork& network, torch::optim::Adam& adam, RunState& state,
                    std::mt19937_64& rng, const std::string& fingerprint) {
  torch::serialize::InputArchive archive;
  c10::IValue value;
  try {
    archive.load_from(path);
    archive.read("format", value);
  } catch (const c10::Error& error) {
    throw ModelFileError("Train: " + path + " is not a training checkpoint: " + error.what_without_backtrace());
  }
  if (!value.isString() || value.toStringRef() != kCheckpointFormat) {
    throw ModelFileError("Train: " + path + " is not a training checkpoint of this build (" + kCheckpointFormat + ")");
  }
  try {
    archive.read("fingerprint", value);
    const std::string saved = value.toStringRef();
    if (saved != fingerprint) {
      throw std::invalid_argument("Train: cannot resume from " + path +
                                  ": it was made with another configuration or dataset: " +
                                  FirstDifference(saved, fingerprint));
    }
    torch::serialize::InputArchive model;
    archive.read("model", model);
    network->load(model);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    adam.load(optimizer);
    archive.read("iteration", value);
    state.iteration = value.toInt();
    archive.read("learning_rate", value);
    state.learning_rate = value.toDouble();
    archive.read("best_validation_loss", value);
    state.best_validation_loss = value.toDouble();
    archive.read("evaluations_since_best", value);
    state.evaluations_since_best = value.toInt();
    archive.read("has_last_validation_loss", value);
    const bool has_last = value.toBool();
    archive.read("last_validation_loss", value);
    if (has_last) state.last_validation_loss = value.toDouble();
    archive.read("sampler_rng", value);
    std::istringstream rng_text(value.toStringRef());
    rng_text >> rng;
    if (!rng_text) throw ModelFileError("Train: " + path + ": the sampler's generator state does not read back");
    torch::Tensor generator_state;
    archive.read("torch_rng", generator_state, /*is_buffer=*/true);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(generator_state);
  } catch (const c10::Error& error) {
    throw ModelFileError("Train: checkpoint " + path + " does not read back: " + error.what_without_backtrace());
  }
  SetLearningRate(adam, state.learning_rate);
}

}  // namespace

TrainingConfig TrainingConfig::FromConfig(const ConfigNode& node) {
  TrainingConfig c;
  c.batch_size = node.GetInRange<int>("batch_size", 1, kMaxBatchSize, c.batch_size);
  c.learning_rate = node.GetInRange<double>("learning_rate", 1e-12, 1.0, c.learning_rate);
  c.adam_beta1 = node.GetInRange<double>("adam_beta1", 0.0, 0.999999, c.adam_beta1);
  c.adam_beta2 = node.GetInRange<double>("adam_beta2", 0.0, 0.999999, c.adam_beta2);
  if (node.Has("iterations") && node.Has("epochs")) {
    throw node.Error("epochs", "iterations and epochs are both given: the run's length is one or the other");
  }
  c.iterations = node.GetInRange<std::int64_t>("iterations", 1, std::numeric_limits<std::int64_t>::max(), c.iterations);
  if (node.Has("epochs")) c.epochs = node.GetInRange<double>("epochs", 1e-9, kMaxEpochs);
  c.validation_fraction = node.GetInRange<double>("validation_fraction", 0.0, kMaxValidationFraction, c.validation_fraction);
  c.validation_block_frames =
      node.GetInRange<int>("validation_block_frames", 1, std::numeric_limits<int>::max(), c.validation_block_frames);
  const std::int64_t max = std::numeric_limits<std::int64_t>::max();
  c.validate_every = node.GetInRange<std::int64_t>("validate_every", 1, max, c.validate_every);
  c.checkpoint_every = node.GetInRange<std::int64_t>("checkpoint_every", 1, max, c.checkpoint_every);
  c.progress_every = node.GetInRange<std::int64_t>("progress_every", 1, max, c.progress_every);
  c.lr_drop_factor = node.GetInRange<double>("lr_drop_factor", 1e-6, 1.0, c.lr_drop_factor);
  c.lr_patience = node.GetInRange<int>("lr_patience", 1, std::numeric_limits<int>::max(), c.lr_patience);
  c.seed = node.GetInRange<std::int64_t>("seed", 0, max, c.seed);
  c.threads = node.GetInRange<int>("threads", 1, kMaxThreads, c.threads);
  if (const auto augmentation = node.OptionalChild("augmentation")) {
    c.augmentation = AugmentationConfig::FromConfig(*augmentation);
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& error) {
    throw node.Error("", error.what());
  }
  return c;
}

void TrainingConfig::Validate() const {
  Require(batch_size >= 1 && batch_size <= kMaxBatchSize,
          "batch_size = " + std::to_string(batch_size) + " is not in [1, " + std::to_string(kMaxBatchSize) + "]");
  Require(learning_rate > 0.0 && learning_rate <= 1.0, "learning_rate = " + Number(learning_rate) + " is not in (0, 1]");
  Require(adam_beta1 >= 0.0 && adam_beta1 < 1.0, "adam_beta1 = " + Number(adam_beta1) + " is not in [0, 1)");
  Require(adam_beta2 >= 0.0 && adam_beta2 < 1.0, "adam_beta2 = " + Number(adam_beta2) + " is not in [0, 1)");
  Require(iterations >= 1, "iterations = " + std::to_string(iterations) + " is not >= 1");
  Require(!epochs || (*epochs > 0.0 && *epochs <= kMaxEpochs),
          "epochs = " + Number(epochs.value_or(0)) + " is not in (0, " + Number(kMaxEpochs) + "]");
  Require(validation_fraction >= 0.0 && validation_fraction <= kMaxValidationFraction,
          "validation_fraction = " + Number(validation_fraction) + " is not in [0, " + Number(kMaxValidationFraction) + "]");
  Require(validation_block_frames >= 1, "validation_block_frames = " + std::to_string(validation_block_frames) + " is not >= 1");
  Require(validate_every >= 1, "validate_every = " + std::to_string(validate_every) + " is not >= 1");
  Require(checkpoint_every >= 1, "checkpoint_every = " + std::to_string(checkpoint_every) + " is not >= 1");
  Require(progress_every >= 1, "progress_every = " + std::to_string(progress_every) + " is not >= 1");
  Require(lr_drop_factor > 0.0 && lr_drop_factor <= 1.0, "lr_drop_factor = " + Number(lr_drop_factor) + " is not in (0, 1]");
  Require(lr_patience >= 1, "lr_patience = " + std::to_string(lr_patience) + " is not >= 1");
  Require(seed >= 0, "seed = " + std::to_string(seed) + " is not >= 0");
  Require(threads >= 1 && threads <= kMaxThreads,
          "threads = " + std::to_string(threads) + " is not in [1, " + std::to_string(kMaxThreads) + "]");
  augmentation.Validate();
}

std::int64_t TrainingConfig::TotalIterations(std::size_t training_samples) const {
  if (!epochs) return iterations;
  const double steps = std::ceil(*epochs * static_cast<double>(training_samples) / static_cast<double>(batch_size));
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
}

TrainerConfig TrainerConfig::FromConfig(const ConfigNode& root) {
  TrainerConfig c;
  if (const auto network = root.OptionalChild("network")) c.network = NetworkConfig::FromConfig(*network);
  if (const auto loss = root.OptionalChild("loss")) c.loss = LossConfig::FromConfig(*loss);
  if (const auto training = root.OptionalChild("training")) c.training = TrainingConfig::FromConfig(*training);
  root.RejectUnknownKeys();
  return c;
}

TrainerConfig TrainerConfig::LoadFile(const std::string& path) { return FromConfig(ConfigNode::LoadFile(path)); }

void TrainerConfig::Validate() const {
  network.Validate();
  loss.Validate();
  training.Validate();
}

BalancedSampler::BalancedSampler(const std::vector<std::size_t>& indices, const std::vector<Command>& commands) {
  if (indices.empty() || indices.size() != commands.size()) {
    throw std::invalid_argument("BalancedSampler: " + std::to_string(indices.size()) + " indices and " +
                                std::to_string(commands.size()) + " commands: need as many, and at least one");
  }
  std::vector<std::vector<std::size_t>> by_branch(kCommandCount);
  for (std::size_t i = 0; i < indices.size(); ++i) {
    by_branch[static_cast<std::size_t>(BranchIndex(commands[i]))].push_back(indices[i]);
  }
  for (int b = 0; b < kCommandCount; ++b) {
    if (by_branch[static_cast<std::size_t>(b)].empty()) continue;
    by_command_.push_back(std::move(by_branch[static_cast<std::size_t>(b)]));
    commands_.push_back(CommandOfBranch(b));
  }
}

std::vector<std::size_t> BalancedSampler::Draw(int batch_size, std::int64_t iteration, std::mt19937_64& rng) const {
  const auto k = static_cast<std::int64_t>(by_command_.size());
  const std::int64_t each = batch_size / k;
  const std::int64_t extra = batch_size % k;
  const std::int64_t first_extra = iteration % k;
  std::vector<std::size_t> batch;
  batch.reserve(static_cast<std::size_t>(batch_size));
  for (std::int64_t c = 0; c < k; ++c) {
    // Command c gets one of the leftovers when it is among the `extra` after first_extra.
    const bool gets_extra = (c - first_extra + k) % k < extra;
    const auto& pool = by_command_[static_cast<std::size_t>(c)];
    std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
    for (std::int64_t i = 0; i < each + (gets_extra ? 1 : 0); ++i) batch.push_back(pool[pick(rng)]);
  }
  return batch;
}

std::vector<Command> BalancedSampler::commands() const { return commands_; }

std::string ModelPath(const std::string& output_dir) { return (fs::path(output_dir) / "model.pt").string(); }
std::string CheckpointPath(const std::string& output_dir) { return (fs::path(output_dir) / "checkpoint.pt").string(); }
std::string BestModelPath(const std::string& output_dir) { return (fs::path(output_dir) / "best_model.pt").string(); }

TrainingInfo MakeTrainingInfo(const TrainerConfig& config, const TrainingDataset& dataset, std::int64_t iterations,
                              const std::optional<double>& validation_loss) {
  TrainingInfo info;
  for (const DatasetFolder& folder : dataset.folders) {
    info.datasets.push_back({folder.path, folder.content_hash, static_cast<std::int64_t>(folder.samples)});
  }
  info.iterations = iterations;
  info.seed = config.training.seed;
  info.batch_size = config.training.batch_size;
  info.validation_fraction = config.training.validation_fraction;
  info.validation_loss = validation_loss;
  info.git_commit = SVR_GIT_COMMIT;
  return info;
}

TrainResult Train(const TrainerConfig& config, const TrainingDataset& dataset, const TrainOptions& options) {
  config.Validate();
  const TrainingConfig& t = config.training;
  if (options.output_dir.empty()) throw std::invalid_argument("Train: no output folder given");
  const std::string model_path = ModelPath(options.output_dir);
  const std::string checkpoint_path = CheckpointPath(options.output_dir);
  std::error_code error;
  if (!options.resume) {
    for (const std::string& path : {model_path, checkpoint_path}) {
      if (fs::exists(path, error)) {
        throw std::invalid_argument("Train: " + path + " exists: the output folder holds an earlier run; resume it (--resume) or choose another folder");
      }
    }
  } else if (!fs::is_regular_file(checkpoint_path, error)) {
    throw std::invalid_argument("Train: cannot resume: " + checkpoint_path + " does not exist");
  }
  const DatasetSplit split = SplitByBlocks(dataset, t.validation_fraction, t.validation_block_frames);
  if (split.train.empty()) throw std::invalid_argument("Train: no training sample left after the validation split");
  std::vector<Command> train_commands;
  train_commands.reserve(split.train.size());
  for (const std::size_t i : split.train) train_commands.push_back(dataset.samples[i].command);
  const BalancedSampler sampler(split.train, train_commands);
  const std::int64_t total = t.TotalIterations(split.train.size());
  fs::create_directories(options.output_dir, error);
  if (error) throw ModelFileError("Train: cannot create " + options.output_dir + ": " + error.message());

  torch::set_num_threads(t.threads);
  torch::manual_seed(static_cast<std::uint64_t>(t.seed));
  CilNetwork network(config.network);
  network->train();
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(t.learning_rate)
                                                     .betas(std::make_tuple(t.adam_beta1, t.adam_beta2)));
  std::mt19937_64 rng(static_cast<std::uint64_t>(t.seed));
  RunState state;
  state.learning_rate = t.learning_rate;
  const std::string fingerprint = Fingerprint(config, dataset);
  if (options.resume) {
    LoadCheckpoint(checkpoint_path, network, adam, state, rng, fingerprint);
    network->train();
    if (state.iteration > total) {
      throw std::invalid_argument("Train: the checkpoint " + checkpoint_path + " is at iteration " +
                                  std::to_string(state.iteration) + ", beyond the " + std::to_string(total) +
                                  " this run is to make");
    }
  }

  TrainResult result;
  result.start_iteration = state.iteration;
  result.train_samples = split.train.size();
  result.validation_samples = split.validation.size();
  result.checkpoint_path = checkpoint_path;
  const auto session_start = Clock::now();
  auto window_start = session_start;
  std::int64_t window_iterations = 0;
  LossReport window_sum;
  const auto epoch_of = [&](std::int64_t iteration) {
    return static_cast<double>(iteration) * t.batch_size / static_cast<double>(split.train.size());
  };
  const auto make_progress = [&]() {
    TrainingProgress progress;
    progress.iteration = state.iteration;
    progress.total_iterations = total;
    progress.epoch = epoch_of(state.iteration);
    progress.learning_rate = state.learning_rate;
    const double session_s = std::chrono::duration<double>(Clock::now() - session_start).count();
    const std::int64_t session_iterations = state.iteration - result.start_iteration;
    if (session_iterations > 0) {
      progress.eta_s = session_s / static_cast<double>(session_iterations) * static_cast<double>(total - state.iteration);
    }
    return progress;
  };

  while (state.iteration < total) {
    const std::vector<std::size_t> indices = sampler.Draw(t.batch_size, state.iteration, rng);
    const Batch batch = MakeBatch(dataset, indices, config.network, &t.augmentation, &rng);
    const CilOutput output = network->forward(batch.image, batch.speed);
    const LossTerms terms = ComputeLoss(output, batch.branch, batch.actions, batch.speed, config.loss);
    adam.zero_grad();
    terms.total.backward();
    adam.step();
    ++state.iteration;
    Accumulate(window_sum, Report(terms), 1.0);
    ++window_iterations;

    const bool last = state.iteration == total;
    const bool validate = !split.validation.empty() && (state.iteration % t.validate_every == 0 || last);
    const bool stop = !last && options.stop_requested && options.stop_requested();
    const bool checkpoint = state.iteration % t.checkpoint_every == 0 || last || stop;
    const bool report = validate || checkpoint || last || state.iteration % t.progress_every == 0;
    if (!report) continue;

    TrainingProgress progress = make_progress();
    const double window_s = std::chrono::duration<double>(Clock::now() - window_start).count();
    progress.samples_per_s = window_s > 0 ? static_cast<double>(window_iterations * t.batch_size) / window_s : 0.0;
    progress.train = Scaled(window_sum, 1.0 / static_cast<double>(window_iterations));
    if (validate) {
      const LossReport validation = Validate(network, dataset, split.validation, config.loss);
      progress.validation = validation;
      state.last_validation_loss = validation.total;
      if (validation.total < state.best_validation_loss) {
        state.best_validation_loss = validation.total;
        state.evaluations_since_best = 0;
        progress.best = true;
        SaveModel(network, BestModelPath(options.output_dir),
                  MakeTrainingInfo(config, dataset, state.iteration, validation.total));
      } else if (++state.evaluations_since_best >= t.lr_patience && t.lr_drop_factor < 1.0) {
        state.learning_rate *= t.lr_drop_factor;
        SetLearningRate(adam, state.learning_rate);
        state.evaluations_since_best = 0;
        progress.learning_rate_dropped = true;
        progress.learning_rate = state.learning_rate;
      }
    }
    if (checkpoint) {
      SaveCheckpoint(checkpoint_path, network, adam, state, rng, fingerprint);
      progress.checkpointed = true;
    }
    if (options.progress) options.progress(progress);
    window_sum = LossReport{};
    window_iterations = 0;
    window_start = Clock::now();
    if (stop) break;
  }

  result.iterations = state.iteration;
  result.learning_rate = state.learning_rate;
  result.validation_loss = state.last_validation_loss;
  if (std::isfinite(state.best_validation_loss)) result.best_validation_loss = state.best_validation_loss;
  result.finished = state.iteration == total;
  if (result.finished) {
    SaveModel(network, model_path, MakeTrainingInfo(config, dataset, state.iteration, state.last_validation_loss));
    result.model_path = model_path;
  }
  return result;
}

}  // namespace svr::cil
