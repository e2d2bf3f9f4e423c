// svr_bench_policy: the paper's Table II on this machine. For each training dataset (real,
// virtual, no registration, SVR, enhanced SVR) it builds the dataset (svr dataset build's
// core), trains a CIL network on it (svr train's core) and drives it through the paper's
// closed-loop protocol in the loop harness (eval::EvaluateDriver): two target routes with
// turns, each run route_runs times (interventions, missed turns), and the three adversarial
// scenarios, each run scenario_runs times (collision-avoidance success). The privileged expert
// that made the labels runs the same protocol as the reference row. Prints Table II beside
// the paper's rows; with --write-docs <file> it replaces the section "## Policy" of that file.
//
// With several --seeds everything is drawn anew per seed (datasets, training, runs) under
// <work-dir>/seed_<n>/, and a pooled table (all seeds' runs together) follows the per-seed ones.
// Datasets and models are kept under --work-dir; --datasets and --models reuse earlier ones.
// Models are trained `--jobs` at a time, each on one thread (the reduced network trains no
// faster on two threads than on one); runs are evaluated `--jobs` at a time.

#include <algorithm>
#include <fstream>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "docs_section.h"
#include "svr/base/cli.h"
#include "machine.h"
#include "svr/cil/trainer.h"
#include "svr/cil/training_dataset.h"
#include "svr/eval/dataset_builder.h"
#include "svr/eval/policy_evaluation.h"
#include "svr/policy/cil_policy.h"

namespace {

namespace fs = std::filesystem;
namespace eval = svr::eval;
namespace cil = svr::cil;
using eval::DatasetVariant;

struct Options {
  std::string work_dir = "out/bench_policy";
  std::string datasets_dir;  // reuse: <dir>/<variant>/
  std::string models_dir;    // reuse: <dir>/<variant>/model.pt
  std::string train_config = "deploy/config/train.yaml";
  std::uint64_t samples = 2000;
  std::int64_t iterations = 1500;
  double width = 0.25;
  std::vector<std::uint64_t> seeds{1};
  int jobs = 2;
  int route_runs = 6;
  int scenario_runs = 10;
  double max_run_s = 0;
  std::string view = "real";
  std::string write_docs;
  std::vector<std::string> variants;  // empty: all five
  std::string trace_dir;              // one CSV per run
};

/// Writes every run of @p evaluation to <dir>/<driver>_<scenario>_<run>.csv: the trace.
void WriteTraces(const std::string& dir, const std::string& driver, const eval::DriverEvaluation& evaluation) {
  fs::create_directories(dir);
  for (const eval::EvaluationRun& run : evaluation.runs) {
    const fs::path path = fs::path(dir) / (driver + "_" + run.scenario + "_" + std::to_string(run.run) + ".csv");
    std::ofstream out(path);
    out << "t_s,x_m,y_m,yaw_rad,speed_mps,progress_m,command,steer,throttle,brake,placed\n";
    for (const eval::RunTracePoint& p : run.trace) {
      out << p.t_s << ',' << p.x_m << ',' << p.y_m << ',' << p.yaw_rad << ',' << p.speed_mps << ',' << p.progress_m
          << ',' << p.command << ',' << p.steer << ',' << p.throttle << ',' << p.brake << ',' << (p.placed ? 1 : 0)
          << '\n';
    }
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
}

const std::vector<std::string>& Routes() {
  static const std::vector<std::string> routes = {"deploy/scenarios/turns.yaml", "deploy/scenarios/turns_east.yaml"};
  return routes;
}
const std::vector<std::string>& Scenarios() {
  static const std::vector<std::string> scenarios = {"deploy/scenarios/cut_in.yaml",
                                                     "deploy/scenarios/car_following.yaml",
                                                     "deploy/scenarios/red_light.yaml"};
  return scenarios;
}

// The paper's Table II, for the printed comparison (the real dataset is omitted there: "it
// always collides with the obstacle vehicle").
struct PaperRow {
  DatasetVariant variant;
  double interventions, missed_turn, cut_in, car_following, red_light, average;
};
const PaperRow kPaper[] = {
    {DatasetVariant::kVirtual, 3.33, 0.667, 0.1, 0.4, 0.2, 0.23},
    {DatasetVariant::kNoRegistration, 1.0, 0.111, 0.5, 0.6, 0.5, 0.53},
    {DatasetVariant::kSvr, 0.67, 0.111, 0.6, 0.7, 0.7, 0.67},
    {DatasetVariant::kEnhancedSvr, 0.33, 0.056, 0.9, 1.0, 0.7, 0.87},
};

// Wilson score interval (95 %) of k successes in n trials, as "[lo, hi]".
std::string Wilson(int k, int n) {
  if (n == 0) return "";
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double centre = (p + z * z / (2.0 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z * z / n);
  char text[48];
  std::snprintf(text, sizeof(text), "[%.2f, %.2f]", std::max(0.0, centre - half), std::min(1.0, centre + half));
  return text;
}

std::string Fixed(double value, int digits) {
  if (!std::isfinite(value)) return "–";
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

const char* RowName(DatasetVariant v) {
  switch (v) {
    case DatasetVariant::kReal: return "real dataset";
    case DatasetVariant::kVirtual: return "virtual dataset";
    case DatasetVariant::kNoRegistration: return "no-registration synthesized dataset";
    case DatasetVariant::kSvr: return "SVR dataset";
    case DatasetVariant::kEnhancedSvr: return "enhanced SVR dataset";
  }
  return "";
}

// Runs @p work(i) for i in [0, n) on @p jobs threads; the first exception stops the others
// from taking new work and is rethrown here.
void Parallel(int n, int jobs, const std::function<void(int)>& work) {
  std::atomic<int> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, std::min(jobs, n)); ++t) {
    threads.emplace_back([&] {
      for (int i = next++; i < n; i = next++) {
        try {
          work(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          next = n;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  if (failure) std::rethrow_exception(failure);
}

struct Row {
  std::string name;
  eval::DriverEvaluation evaluation;
  std::optional<DatasetVariant> variant;
  double train_s = 0;
  std::optional<double> validation_loss;
};

// Mean of @p values with a normal 95 % interval, as "m [lo, hi]".
std::string MeanInterval(const std::vector<double>& values, int digits) {
  if (values.empty()) return "–";
  double sum = 0, sum2 = 0;
  for (const double v : values) sum += v;
  const double mean = sum / static_cast<double>(values.size());
  for (const double v : values) sum2 += (v - mean) * (v - mean);
  const double n = static_cast<double>(values.size());
  const double half = values.size() > 1 ? 1.96 * std::sqrt(sum2 / (n - 1) / n) : 0.0;
  return Fixed(mean, digits) + " [" + Fixed(std::max(0.0, mean - half), digits) + ", " + Fixed(mean + half, digits) + "]";
}

std::string Table(const std::vector<Row>& rows, bool with_paper) {
  std::ostringstream os;
  os << "| training data | # intervention (per route run) | # missed-turn | route driven (m per run) | cut-in | "
        "car-following | running the red light | average |\n";
  os << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const Row& row : rows) {
    const eval::DriverEvaluation& e = row.evaluation;
    int turns = 0, missed = 0;
    std::vector<double> interventions, driven;
    for (const auto& r : e.runs) {
      if (r.kind == eval::EvaluationRun::Kind::kRoute) {
        turns += r.junctions;
        missed += r.missed_turns;
        interventions.push_back(r.interventions);
        driven.push_back(r.progress_m);
      }
    }
    os << "| " << row.name << " | " << MeanInterval(interventions, 2) << " | " << Fixed(100 * e.MissedTurnRate(), 1)
       << " % (" << missed << "/" << turns << ") | " << MeanInterval(driven, 1) << " |";
    for (const char* name : {"cut_in", "car_following", "red_light"}) {
      int n = 0, k = 0;
      for (const auto& r : e.runs) {
        if (r.kind == eval::EvaluationRun::Kind::kScenario && r.scenario == name) {
          ++n;
          k += r.success ? 1 : 0;
        }
      }
      os << " " << Fixed(e.SuccessRate(name), 2) << " " << Wilson(k, n) << " |";
    }
    os << " " << Fixed(e.AverageSuccessRate(), 2) << " |\n";
  }
  if (!with_paper) return os.str();
  for (const PaperRow& p : kPaper) {
    os << "| paper: " << RowName(p.variant) << " | " << Fixed(p.interventions, 2) << " | " << Fixed(100 * p.missed_turn, 1)
       << " % | | " << Fixed(p.cut_in, 1) << " | " << Fixed(p.car_following, 1) << " | " << Fixed(p.red_light, 1) << " | "
       << Fixed(p.average, 2) << " |\n";
  }
  return os.str();
}

// One seed's datasets, models and evaluation.
struct SeedResult {
  std::uint64_t seed = 0;
  std::vector<Row> rows;  // the expert first
  double wall_s = 0, dataset_s = 0;
};

SeedResult RunSeed(const Options& o, std::uint64_t seed, const std::string& work_dir,
                   const std::vector<DatasetVariant>& variants, std::mutex& print) {
  const auto started = std::chrono::steady_clock::now();
  SeedResult result;
  result.seed = seed;
  // 1. Datasets.
  std::string datasets = o.datasets_dir;
  double& dataset_s = result.dataset_s;
  if (datasets.empty()) {
    datasets = (fs::path(work_dir) / "datasets").string();
    eval::DatasetBuildConfig build;
    build.output_dir = datasets;
    build.scenarios = Routes();
    build.scenarios.insert(build.scenarios.end(), Scenarios().begin(), Scenarios().end());
    build.samples = o.samples;
    build.variants = variants;
    build.seed = seed;
    std::printf("seed %llu: building the datasets (%llu frames each) in %s\n", static_cast<unsigned long long>(seed), static_cast<unsigned long long>(o.samples),
                datasets.c_str());
    const eval::DatasetBuildReport report =
        eval::BuildDatasets(build, [](const eval::EpisodeRecord& e, std::uint64_t done, std::uint64_t total, double) {
          std::printf("  %-10s episode %3llu %-14s %4llu frames  (%llu/%llu)\n", e.pass.c_str(),
                      static_cast<unsigned long long>(e.index), e.scenario.c_str(),
                      static_cast<unsigned long long>(e.frames), static_cast<unsigned long long>(done),
                      static_cast<unsigned long long>(total));
          std::fflush(stdout);
        });
    dataset_s = report.elapsed_s;
  }

  // 2. Models.
  std::map<DatasetVariant, std::string> models;
  std::map<DatasetVariant, std::pair<double, std::optional<double>>> training;  // wall s, validation loss
  if (!o.models_dir.empty()) {
    for (DatasetVariant v : variants) models[v] = (fs::path(o.models_dir) / eval::VariantName(v) / "model.pt").string();
  } else {
    cil::TrainerConfig trainer = o.train_config.empty() ? cil::TrainerConfig{} : cil::TrainerConfig::LoadFile(o.train_config);
    trainer.network.width_multiplier = o.width;
    trainer.training.iterations = o.iterations;
    trainer.training.epochs.reset();
    trainer.training.seed = static_cast<std::int64_t>(seed);
    trainer.training.threads = 1;
    trainer.training.validate_every = std::max<std::int64_t>(1, o.iterations / 5);
    // Ten validation blocks in a dataset at least (100 frames each from 1000 frames on).
    trainer.training.validation_block_frames = static_cast<int>(std::clamp<std::uint64_t>(o.samples / 10, 1, 100));
    trainer.training.checkpoint_every = o.iterations;
    trainer.training.progress_every = std::max<std::int64_t>(1, o.iterations / 10);
    std::printf("training %zu models (width %.3g, %lld iterations, %d at a time)\n", variants.size(), o.width,
                static_cast<long long>(o.iterations), o.jobs);
    std::vector<std::string> paths(variants.size());
    std::vector<std::pair<double, std::optional<double>>> results(variants.size());
    Parallel(static_cast<int>(variants.size()), o.jobs, [&](int i) {
      const DatasetVariant v = variants[static_cast<std::size_t>(i)];
      const auto t0 = std::chrono::steady_clock::now();
      const cil::TrainingDataset data =
          cil::LoadTrainingDatasets({(fs::path(datasets) / eval::VariantName(v)).string()});
      cil::TrainOptions options;
      options.output_dir = (fs::path(work_dir) / "models" / eval::VariantName(v)).string();
      const char* name = eval::VariantName(v);
      options.progress = [&, name](const cil::TrainingProgress& p) {
        std::lock_guard<std::mutex> lock(print);
        std::printf("  %-16s iter %6lld/%lld loss %.4f%s  %.0f samples/s  ETA %.0f s\n", name,
                    static_cast<long long>(p.iteration), static_cast<long long>(p.total_iterations), p.train.total,
                    p.validation ? (" val " + Fixed(p.validation->total, 4)).c_str() : "", p.samples_per_s, p.eta_s);
        std::fflush(stdout);
      };
      const cil::TrainResult result = cil::Train(trainer, data, options);
      paths[static_cast<std::size_t>(i)] = result.model_path;
      results[static_cast<std::size_t>(i)] = {
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), result.validation_loss};
    });
    for (std::size_t i = 0; i < variants.size(); ++i) {
      models[variants[i]] = paths[i];
      training[variants[i]] = results[i];
    }
  }

  // 3. The protocol, for the expert and every model.
  eval::EvaluationProtocol protocol;
  protocol.routes = Routes();
  protocol.scenarios = Scenarios();
  protocol.route_runs = o.route_runs;
  protocol.scenario_runs = o.scenario_runs;
  protocol.seed = seed;
  protocol.max_run_s = o.max_run_s;
  protocol.view = o.view == "ar" ? eval::DriverView::kAr : eval::DriverView::kReal;
  std::vector<Row>& rows = result.rows;
  rows.resize(variants.size() + 1);
  rows[0].name = "expert (privileged, makes the labels)";
  for (std::size_t i = 0; i < variants.size(); ++i) {
    rows[i + 1].name = RowName(variants[i]);
    rows[i + 1].variant = variants[i];
    if (training.count(variants[i]) > 0) {
      rows[i + 1].train_s = training[variants[i]].first;
      rows[i + 1].validation_loss = training[variants[i]].second;
    }
  }
  std::printf("evaluating %zu drivers: %zu routes x %d runs, %zu scenarios x %d runs each\n", rows.size(),
              protocol.routes.size(), protocol.route_runs, protocol.scenarios.size(), protocol.scenario_runs);
  Parallel(static_cast<int>(rows.size()), o.jobs, [&](int i) {
    Row& row = rows[static_cast<std::size_t>(i)];
    eval::DriverFactory factory;
    if (row.variant) {
      const std::string model = models.at(*row.variant);
      factory = [model](const svr::policy::PolicyContext& context) -> std::unique_ptr<svr::policy::Policy> {
        svr::policy::CilPolicyConfig config;
        config.model_path = model;
        config.target_speed_mps = context.target_speed_mps;
        return std::make_unique<svr::policy::CilPolicy>(config);
      };
    }
    row.evaluation = eval::EvaluateDriver(row.name, protocol, factory, [&](const eval::EvaluationRun& r, int done, int total) {
      std::lock_guard<std::mutex> lock(print);
      std::printf("  %-38s %3d/%d %-14s run %2d: %d interventions, %d missed turns, %s, %.1f m\n", row.name.c_str(),
                  done, total, r.scenario.c_str(), r.run, r.interventions, r.missed_turns,
                  r.agent_collision ? "COLLIDED with an agent" : r.success || r.kind == eval::EvaluationRun::Kind::kRoute ? "no agent collision" : "too little progress", r.progress_m);
      std::fflush(stdout);
    });
  });

  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"svr_bench_policy: the paper's Table II (CIL trained on each dataset, closed loop)"};
  app.add_option("--work-dir", o.work_dir, "datasets and models are written here")->capture_default_str();
  app.add_option("--datasets", o.datasets_dir, "reuse datasets: <dir>/<variant>/ (svr dataset build's output)");
  app.add_option("--models", o.models_dir, "reuse models: <dir>/<variant>/model.pt");
  app.add_option("--train-config", o.train_config, "trainer config (network, loss, training)")->capture_default_str();
  app.add_option("--samples", o.samples, "frames per dataset")->check(CLI::Range(1, 10000000))->capture_default_str();
  app.add_option("--iterations", o.iterations, "training iterations per model")->check(CLI::Range(1, 10000000))->capture_default_str();
  app.add_option("--width", o.width, "network width multiplier (1 = CIL, 0.25 = reduced)")->capture_default_str();
  app.add_option("--seeds", o.seeds, "seeds of datasets, training and evaluation; each seed draws all anew")
      ->capture_default_str();
  app.add_option("--jobs", o.jobs, "models trained / runs evaluated at a time")->check(CLI::Range(1, 64))->capture_default_str();
  app.add_option("--route-runs", o.route_runs, "runs per target route (paper: 6)")->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--scenario-runs", o.scenario_runs, "runs per scenario (paper: 10)")->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--max-run-s", o.max_run_s, "cap a run's drive, s (0 = the scenario's duration)")->capture_default_str();
  app.add_option("--view", o.view, "what the learned driver sees: real (the paper's test) or ar")
      ->check(CLI::IsMember({"real", "ar"}))
      ->capture_default_str();
  app.add_option("--variants", o.variants, "datasets to build, train and evaluate (default all five)")
      ->check([](const std::string& name) {
        return eval::VariantFromName(name) ? std::string() : "not a dataset variant: " + name;
      });
  app.add_option("--trace-dir", o.trace_dir, "write each run's trace (pose, speed, command, action at 2 Hz) as CSV here");
  app.add_option("--write-docs", o.write_docs, "replace the '## Policy' section of this markdown file");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  if (o.seeds.size() > 1 && (!o.datasets_dir.empty() || !o.models_dir.empty())) {
    std::fprintf(stderr, "svr_bench_policy: --datasets and --models reuse one seed's data: give one seed\n");
    return 2;
  }
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  std::mutex print;
  try {
    if (!o.write_docs.empty()) svr::bench::CheckDocsWritable(o.write_docs);
    std::vector<DatasetVariant> variants(eval::kDatasetVariants.begin(), eval::kDatasetVariants.end());
    if (!o.variants.empty()) {
      variants.clear();
      for (const DatasetVariant v : eval::kDatasetVariants) {
        if (std::find(o.variants.begin(), o.variants.end(), eval::VariantName(v)) != o.variants.end()) variants.push_back(v);
      }
    }

    const bool several = o.seeds.size() > 1;
    const auto seed_dir = [&](const std::string& dir, std::uint64_t seed) {
      return several ? (fs::path(dir) / ("seed_" + std::to_string(seed))).string() : dir;
    };
    std::vector<SeedResult> results;
    for (const std::uint64_t seed : o.seeds) {
      results.push_back(RunSeed(o, seed, seed_dir(o.work_dir, seed), variants, print));
      const SeedResult& result = results.back();
      if (!o.trace_dir.empty()) {
        const std::string dir = seed_dir(o.trace_dir, seed);
        for (const Row& row : result.rows) {
          WriteTraces(dir, row.variant ? eval::VariantName(*row.variant) : "expert", row.evaluation);
        }
        std::printf("traces in %s\n", dir.c_str());
      }
      std::printf("\nseed %llu (%.0f s, datasets %.0f s)\n%s\n", static_cast<unsigned long long>(seed), result.wall_s,
                  result.dataset_s, Table(result.rows, !several).c_str());
      std::fflush(stdout);
    }
    // All seeds' runs together, row by row.
    std::vector<Row> pooled = results.front().rows;
    for (std::size_t k = 1; k < results.size(); ++k) {
      for (std::size_t i = 0; i < pooled.size(); ++i) {
        const auto& runs = results[k].rows[i].evaluation.runs;
        pooled[i].evaluation.runs.insert(pooled[i].evaluation.runs.end(), runs.begin(), runs.end());
      }
    }
    const std::string pooled_table = Table(pooled, true);
    if (several) std::printf("all %zu seeds pooled\n%s\n", results.size(), pooled_table.c_str());
    const double wall_s = elapsed();
    std::printf("wall time %.0f s\n", wall_s);

    if (!o.write_docs.empty()) {
      std::string seeds;
      for (const std::uint64_t seed : o.seeds) seeds += (seeds.empty() ? "" : ", ") + std::to_string(seed);
      std::ostringstream md;
      md << "## Policy\n\n"
         << "The paper's Table II on this machine: a CIL network trained on each dataset and driven through the "
            "paper's closed-loop protocol in the loop harness (docs/learning.md).\n\n"
         << "Command: `" << svr::bench::CommandLine(argc, argv) << "` (" << svr::bench::UtcMinuteNow() << ", "
         << svr::bench::CpuModel() << ", load " << svr::bench::LoadAverage1Min() << " at the end; wall time "
         << Fixed(wall_s / 60, 1) << " min).\n\n"
         << "Sizes: "
         << (o.datasets_dir.empty() ? std::to_string(o.samples) + " frames per dataset" : "datasets from " + o.datasets_dir)
         << "; "
         << (o.models_dir.empty() ? "network width " + Fixed(o.width, 3) + ", " + std::to_string(o.iterations) +
                                        " training iterations of batch 120 per model"
                                  : "models from " + o.models_dir + " (their side files give the training)")
         << "; " << Routes().size() << " routes x " << o.route_runs << " runs, " << Scenarios().size() << " scenarios x "
         << o.scenario_runs << " runs per seed; seed" << (several ? "s " : " ") << seeds
         << " (each seed draws datasets, training and runs anew); the learned driver sees the "
         << (o.view == "ar" ? "AR image" : "physical world's camera")
         << ". A scenario run succeeds with no agent touched and at least " << eval::EvaluationProtocol{}.min_progress_m
         << " m of its route driven (standing still is no success). Success rates with their 95 % Wilson intervals, "
            "interventions and route metres driven per run with a normal 95 % interval of the mean.\n\n";
      if (several) md << "All " << results.size() << " seeds pooled:\n\n";
      md << pooled_table << "\n";
      for (const SeedResult& result : results) {
        if (several) {
          md << "Seed " << result.seed << " (" << Fixed(result.wall_s / 60, 1) << " min, datasets "
             << Fixed(result.dataset_s / 60, 1) << " min):\n\n"
             << Table(result.rows, false) << "\n";
        }
        if (!o.models_dir.empty()) continue;
        md << "| model (seed " << result.seed << ") | training wall time | validation loss |\n| --- | --- | --- |\n";
        for (const Row& row : result.rows) {
          if (!row.variant) continue;
          md << "| " << row.name << " | " << Fixed(row.train_s, 0) << " s | "
             << (row.validation_loss ? Fixed(*row.validation_loss, 4) : std::string("–")) << " |\n";
        }
        md << "\n";
      }
      svr::bench::WriteDocsSection(o.write_docs, md.str());
      std::printf("wrote the Policy section of %s\n", o.write_docs.c_str());
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "svr_bench_policy: %s\n", error.what());
    return 1;
  }
  return 0;
}
