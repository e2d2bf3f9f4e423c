#include "svr/eval/dataset_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "dataset_manifest.h"
#include "svr/dataset/dataset_writer.h"
#include "svr/eval/camera_pipeline.h"
#include "svr/eval/closed_loop.h"
#include "svr/scenario/scenario.h"
#include "svr/world/world_loader.h"

namespace svr::eval {
namespace {

namespace fs = std::filesystem;

constexpr std::uint8_t kSourceExpert = 2;  // svr_msgs DriveCommand SOURCE_EXPERT

void Require(bool ok, const std::string& field, const std::string& rule, const std::string& value) {
  if (!ok) throw std::invalid_argument("DatasetBuildConfig." + field + " must be " + rule + " (got " + value + ")");
}

std::string Text(double value) {
  std::ostringstream os;
  os << value;
  return os.str();
}

const char* RegistrationOf(DatasetVariant variant) {
  switch (variant) {
    case DatasetVariant::kReal: return "none (the real camera: nothing composited)";
    case DatasetVariant::kVirtual: return "none (the twin's camera)";
    case DatasetVariant::kNoRegistration: return "none: agents composited with the identity transform";
    case DatasetVariant::kSvr:
    case DatasetVariant::kEnhancedSvr: return "NC + MAAF";
  }
  return "";
}

cv::Mat Bgr(const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

// One drive's passes of the pipeline: each stage a CameraPipeline, chained in order, stage 0
// the outermost (its callback fires last for a frame, when every inner stage has its sample).
struct Stages {
  std::vector<std::optional<synthesis::SynthesisConfig>> synthesis;
};

struct EpisodeSpec {
  std::string pass;
  std::string scenario_path;
  std::uint64_t index = 0;
  std::uint64_t seed = 0;
  bool drop_agents = false;
  const world::World* vary_appearance_of = nullptr;  // the twin, when the look is varied
};

using FrameSink = std::function<void(const std::vector<const CameraSample*>& stages, const ClosedLoop& loop)>;

EpisodeRecord RunEpisode(const DatasetBuildConfig& config, const EpisodeSpec& spec, const Stages& stages,
                         const FrameSink& on_frame, const std::function<bool()>& done) {
  LoopConfig loop_config =
      LoopConfig::CameraDrive(spec.scenario_path, config.frame_rate_hz, config.rest_s, config.max_episode_s);
  loop_config.as_built = true;
  SteeringNoiseConfig noise = config.steering_noise;
  noise.seed = DeriveSeed(spec.seed, 1);
  loop_config.steering_noise = noise;
  StopAndGoConfig stops = config.stop_and_go;
  stops.seed = DeriveSeed(spec.seed, 5);
  loop_config.stop_and_go = stops;
  loop_config.driver_sees_lights = config.expert_obeys_lights;
  const bool drop_agents = spec.drop_agents;
  const ScenarioVariation variation = config.scenario_variation;
  const std::uint64_t scenario_seed = DeriveSeed(spec.seed, 2);
  loop_config.edit_scenario = [=](scenario::Scenario& scenario) {
    if (drop_agents) scenario.agents.clear();
    VaryScenario(scenario, variation, scenario_seed);
  };
  if (spec.vary_appearance_of != nullptr) {
    const world::World* twin = spec.vary_appearance_of;
    const AppearanceVariation appearance = config.appearance_variation;
    const std::uint64_t appearance_seed = DeriveSeed(spec.seed, 3);
    loop_config.edit_physical = [=](world::Perturbation& perturbation) {
      VaryAppearance(perturbation, *twin, appearance, appearance_seed);
    };
  }
  ClosedLoop loop(loop_config);

  TwinPoseError pose_error(config.twin_pose_error, DeriveSeed(spec.seed, 4));
  const std::size_t n = stages.synthesis.size();
  std::vector<std::optional<CameraSample>> latest(n);
  std::vector<std::unique_ptr<CameraPipeline>> pipelines(n);
  EpisodeRecord record;
  record.index = spec.index;
  record.pass = spec.pass;
  record.scenario = loop.scenario().name;
  record.scenario_path = spec.scenario_path;
  record.seed = spec.seed;
  for (std::size_t k = n; k-- > 0;) {
    CameraPipelineConfig pipeline_config;
    pipeline_config.synthesis = stages.synthesis[k];
    auto callback = [&, k](const CameraSample& sample) {
      latest[k] = sample;
      if (k != 0 || loop.resting() || done()) return;
      std::vector<const CameraSample*> frame(n);
      for (std::size_t j = 0; j < n; ++j) {
        if (!latest[j] || latest[j]->frame_index != sample.frame_index || !latest[j]->twin) return;
        if (stages.synthesis[j] && !latest[j]->ar) return;
        frame[j] = &*latest[j];
      }
      on_frame(frame, loop);
      ++record.frames;
    };
    pipelines[k] = std::make_unique<CameraPipeline>(loop, pipeline_config, callback,
                                                    k + 1 < n ? pipelines[k + 1].get() : nullptr);
    pipelines[k]->SetPoseSource([&pose_error](Nanoseconds stamp_ns, const Eigen::Isometry3d& X_virtual_base_true) {
      return std::optional<Eigen::Isometry3d>(pose_error.Apply(stamp_ns, X_virtual_base_true));
    });
  }
  while (!done() && loop.Step(pipelines.front().get())) {
  }
  record.drive_s = std::max(0.0, loop.time_s() - config.rest_s);
  const scenario::EpisodeOutcome outcome = loop.monitor().Outcome(0);
  record.passed = outcome.passed;
  record.collisions = outcome.collisions;
  record.road_exits = outcome.road_exits;
  return record;
}

dataset::DatasetRow RowOf(const CameraSample& sample, const ClosedLoop& loop) {
  const policy::DriveDecision& label = loop.label();
  dataset::DatasetRow row;
  row.time_ns = sample.stamp_ns;
  row.image_stamp_ns = sample.stamp_ns;
  row.steer = label.actuators.steer;
  row.throttle = label.actuators.throttle;
  row.brake = label.actuators.brake;
  // The route planner's command, as the learned policy gets it at run time.
  row.command = static_cast<std::uint8_t>(sample.route.command);
  row.drive_source = kSourceExpert;
  row.speed_mps = sample.ego.speed;
  row.speed_age_s = static_cast<double>(sample.stamp_ns - sample.ego_stamp_ns) * 1e-9;
  row.pose_x_m = sample.ego.x;
  row.pose_y_m = sample.ego.y;
  row.pose_yaw_rad = sample.ego.yaw;
  row.pose_age_s = row.speed_age_s;
  row.route_command = row.command;
  row.distance_to_junction_m = sample.route.distance_to_junction_m;
  row.scenario = dataset::ScenarioTags{loop.scenario().name, loop.finished() ? "FINISHED" : "RUNNING", "PENDING"};
  row.collided = !loop.monitor().collisions().empty();
  return row;
}

class Output {
 public:
  Output(const DatasetBuildConfig& config) : config_(config) {
    for (DatasetVariant variant : config.variants) {
      writers_[variant] = std::make_unique<dataset::DatasetWriter>(
          (fs::path(config.output_dir) / VariantName(variant)).string(), config.png_compression);
      counts_[variant];
    }
  }

  bool wants(DatasetVariant variant) const { return writers_.count(variant) > 0; }
  std::uint64_t frames(DatasetVariant variant) const { return wants(variant) ? writers_.at(variant)->frames() : 0; }

  void Write(DatasetVariant variant, const cv::Mat& rgb, const dataset::DatasetRow& row) {
    writers_.at(variant)->Write(Bgr(rgb), row);
    CountRow(counts_[variant], row);
  }

  void Commit(DatasetBuildReport& report) {
    for (auto& [variant, writer] : writers_) {
      VariantCounts& counts = counts_[variant];
      counts.content_hash = writer->ContentHash();
      writer->Commit(Manifest(variant, counts, report));
      report.variants[variant] = counts;
    }
    WriteTopManifest(report);
  }

 private:
  void Common(YAML::Emitter& out) const {
    out << YAML::Key << "samples_requested" << YAML::Value << config_.samples;
    out << YAML::Key << "seed" << YAML::Value << config_.seed;
    out << YAML::Key << "frame_rate_hz" << YAML::Value << config_.frame_rate_hz;
    out << YAML::Key << "enhanced_fraction" << YAML::Value << config_.enhanced_fraction;
    out << YAML::Key << "scenarios" << YAML::Value << YAML::BeginSeq;
    for (const std::string& path : config_.scenarios) out << fs::absolute(path).lexically_normal().string();
    out << YAML::EndSeq;
    const SteeringNoiseConfig& noise = config_.steering_noise;
    out << YAML::Key << "steering_noise" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "events_per_s"
        << YAML::Value << noise.events_per_s << YAML::Key << "min_duration_s" << YAML::Value << noise.min_duration_s
        << YAML::Key << "max_duration_s" << YAML::Value << noise.max_duration_s << YAML::Key << "max_amplitude"
        << YAML::Value << noise.max_amplitude << YAML::EndMap;
    const StopAndGoConfig& stops = config_.stop_and_go;
    out << YAML::Key << "stop_and_go" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "events_per_s"
        << YAML::Value << stops.events_per_s << YAML::Key << "min_stand_s" << YAML::Value << stops.min_stand_s
        << YAML::Key << "max_stand_s" << YAML::Value << stops.max_stand_s << YAML::Key << "brake" << YAML::Value
        << stops.brake << YAML::Key << "min_speed_mps" << YAML::Value << stops.min_speed_mps << YAML::EndMap;
    out << YAML::Key << "expert_obeys_lights" << YAML::Value << config_.expert_obeys_lights;
    const TwinPoseErrorConfig& error = config_.twin_pose_error;
    out << YAML::Key << "twin_pose_error" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
        << "position_std_m" << YAML::Value << error.position_std_m << YAML::Key << "yaw_std_deg" << YAML::Value
        << error.yaw_std_deg << YAML::Key << "correlation_s" << YAML::Value << error.correlation_s << YAML::EndMap;
  }

  std::string Manifest(DatasetVariant variant, const VariantCounts& counts, const DatasetBuildReport& report) const {
    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "svr_dataset 1 (images/*.png + index.csv)";
    out << YAML::Key << "source" << YAML::Value << "svr dataset build (loop harness, expert with steering noise)";
    out << YAML::Key << "variant" << YAML::Value << VariantName(variant);
    out << YAML::Key << "registration" << YAML::Value << RegistrationOf(variant);
    Common(out);
    EmitCounts(out, counts);
    const char* pass = variant == DatasetVariant::kReal ? "no_agents" : "obstacles";
    out << YAML::Key << "episodes" << YAML::Value << YAML::BeginSeq;
    for (const EpisodeRecord& e : report.episodes) {
      if (e.pass != pass && !(variant == DatasetVariant::kEnhancedSvr && e.pass == "appearance")) continue;
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "index" << YAML::Value << e.index << YAML::Key << "pass"
          << YAML::Value << e.pass << YAML::Key << "scenario" << YAML::Value << e.scenario << YAML::Key << "seed"
          << YAML::Value << e.seed << YAML::Key << "frames" << YAML::Value << e.frames << YAML::Key << "drive_s"
          << YAML::Value << e.drive_s << YAML::Key << "passed" << YAML::Value << e.passed << YAML::Key << "collisions"
          << YAML::Value << e.collisions << YAML::Key << "road_exits" << YAML::Value << e.road_exits << YAML::EndMap;
    }
    out << YAML::EndSeq;
    out << YAML::Key << "columns" << YAML::Value << YAML::Flow << dataset::DatasetColumns();
    out << YAML::EndMap;
    return out.c_str();
  }

  void WriteTopManifest(const DatasetBuildReport& report) const {
    YAML::Emitter out;
    out.SetDoublePrecision(9);
    out << YAML::BeginMap;
    out << YAML::Key << "format" << YAML::Value << "svr_datasets 1 (one svr_dataset folder per variant)";
    Common(out);
    out << YAML::Key << "episodes" << YAML::Value << report.episodes.size();
    out << YAML::Key << "elapsed_s" << YAML::Value << report.elapsed_s;
    out << YAML::Key << "variants" << YAML::Value << YAML::BeginMap;
    for (const auto& [variant, counts] : report.variants) {
      out << YAML::Key << VariantName(variant) << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "registration" << YAML::Value << RegistrationOf(variant);
      EmitCounts(out, counts);
      out << YAML::EndMap;
    }
    out << YAML::EndMap << YAML::EndMap;
    WriteFileAtomically((fs::path(config_.output_dir) / "manifest.yaml").string(), std::string(out.c_str()) + "\n");
  }

  const DatasetBuildConfig& config_;
  std::map<DatasetVariant, std::unique_ptr<dataset::DatasetWriter>> writers_;
  std::map<DatasetVariant, VariantCounts> counts_;
};

void CheckOutputFolder(const std::string& dir) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status)) throw std::invalid_argument("dataset build: output '" + dir + "' exists and is not a folder");
  if (!fs::is_empty(dir, ec)) {
    throw std::invalid_argument("dataset build: output folder '" + dir +
                                "' already exists and is not empty; a dataset is never overwritten");
  }
}

}  // namespace

const char* VariantName(DatasetVariant variant) {
  switch (variant) {
    case DatasetVariant::kReal: return "real";
    case DatasetVariant::kVirtual: return "virtual";
    case DatasetVariant::kNoRegistration: return "no_registration";
    case DatasetVariant::kSvr: return "svr";
    case DatasetVariant::kEnhancedSvr: return "enhanced_svr";
  }
  return "unknown";
}

std::optional<DatasetVariant> VariantFromName(const std::string& name) {
  for (DatasetVariant variant : kDatasetVariants) {
    if (name == VariantName(variant)) return variant;
  }
  return std::nullopt;
}

void DatasetBuildConfig::Validate() const {
  Require(!output_dir.empty(), "output_dir", "named", "\"\"");
  Require(!scenarios.empty(), "scenarios", "at least one scenario file", "none");
  Require(!variants.empty(), "variants", "at least one variant", "none");
  for (std::size_t i = 0; i < variants.size(); ++i) {
    Require(std::find(variants.begin(), variants.begin() + static_cast<std::ptrdiff_t>(i), variants[i]) ==
                variants.begin() + static_cast<std::ptrdiff_t>(i),
            "variants", "listed once each", VariantName(variants[i]));
  }
  Require(samples >= 1 && samples <= 10'000'000, "samples", "in [1, 10000000]", std::to_string(samples));
  Require(std::isfinite(enhanced_fraction) && enhanced_fraction >= 0 && enhanced_fraction < 0.05, "enhanced_fraction",
          "in [0, 0.05) (the paper: under 5 %)", Text(enhanced_fraction));
  Require(std::isfinite(frame_rate_hz) && frame_rate_hz > 0 && frame_rate_hz <= 30, "frame_rate_hz", "in (0, 30] Hz",
          Text(frame_rate_hz));
  Require(std::isfinite(rest_s) && rest_s >= 0 && rest_s <= 10, "rest_s", "in [0, 10] s", Text(rest_s));
  Require(std::isfinite(max_episode_s) && max_episode_s >= 0 && max_episode_s <= 3600, "max_episode_s",
          "in [0, 3600] s (0 = the scenario's duration)", Text(max_episode_s));
  Require(png_compression >= 0 && png_compression <= 9, "png_compression", "in 0-9", std::to_string(png_compression));
  steering_noise.Validate();
  stop_and_go.Validate();
  scenario_variation.Validate();
  appearance_variation.Validate();
  twin_pose_error.Validate();
}

DatasetBuildReport BuildDatasets(const DatasetBuildConfig& config, const DatasetBuildProgress& progress) {
  config.Validate();
  CheckOutputFolder(config.output_dir);
  for (const std::string& path : config.scenarios) {
    if (!fs::is_regular_file(path)) throw std::invalid_argument("dataset build: no scenario file '" + path + "'");
  }
  // The twins, for VaryAppearance's material list; loading each scenario here fails a bad one
  // before anything is written.
  std::map<std::string, world::World> twins;
  const auto twin_of = [&](const std::string& scenario_path) -> const world::World& {
    auto it = twins.find(scenario_path);
    if (it == twins.end()) {
      it = twins.emplace(scenario_path, world::LoadWorld(scenario::ScenarioWorldPaths(scenario_path).first)).first;
    }
    return it->second;
  };
  for (const std::string& path : config.scenarios) scenario::LoadScenario(path, twin_of(path));
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  Output output(config);
  DatasetBuildReport report;

  // Runs episodes of one pass, scenarios in turn, until @p target frames are written.
  const auto run_pass = [&](const std::string& pass, std::uint64_t pass_id, std::uint64_t target, const Stages& stages,
                            bool drop_agents, bool vary_appearance, const std::function<std::uint64_t()>& written,
                            const FrameSink& sink) {
    const double pass_started_s = elapsed();
    // Every scenario gets its share even when the pass is shorter than one round of them.
    const std::uint64_t scenarios = config.scenarios.size();
    const std::uint64_t episode_cap = (target + scenarios - 1) / scenarios;
    for (std::uint64_t k = 0; written() < target; ++k) {
      EpisodeSpec spec;
      spec.pass = pass;
      spec.scenario_path = config.scenarios[k % config.scenarios.size()];
      spec.index = report.episodes.size();
      spec.seed = DeriveSeed(config.seed, pass_id * 1'000'003ULL + k);
      spec.drop_agents = drop_agents;
      if (vary_appearance) spec.vary_appearance_of = &twin_of(spec.scenario_path);
      const std::uint64_t before = written();
      const EpisodeRecord record =
          RunEpisode(config, spec, stages, sink, [&] { return written() >= target || written() - before >= episode_cap; });
      report.episodes.push_back(record);
      if (progress) progress(record, written(), target, elapsed() - pass_started_s);
      if (record.frames == 0) {
        throw std::runtime_error("dataset build: episode " + std::to_string(record.index) + " of " + spec.scenario_path +
                                 " gave no frame (is its drive shorter than the rest of " + Text(config.rest_s) + " s?)");
      }
    }
  };

  using V = DatasetVariant;
  const bool virtual_ = output.wants(V::kVirtual);
  const bool none = output.wants(V::kNoRegistration);
  const bool svr = output.wants(V::kSvr);
  const bool enhanced = output.wants(V::kEnhancedSvr);

  // Obstacles: virtual, no registration and SVR from the same frames; enhanced SVR starts as SVR.
  if (virtual_ || none || svr || enhanced) {
    Stages stages;
    int none_stage = -1, svr_stage = -1;
    if (none) {
      none_stage = static_cast<int>(stages.synthesis.size());
      stages.synthesis.emplace_back(synthesis::WithoutRegistration());
    }
    if (svr || enhanced) {
      svr_stage = static_cast<int>(stages.synthesis.size());
      stages.synthesis.emplace_back(synthesis::WithSvrRegistration());
    }
    if (stages.synthesis.empty()) stages.synthesis.emplace_back(std::nullopt);
    const V counted = virtual_ ? V::kVirtual : none ? V::kNoRegistration : svr ? V::kSvr : V::kEnhancedSvr;
    run_pass("obstacles", 1, config.samples, stages, false, false, [&] { return output.frames(counted); },
             [&](const std::vector<const CameraSample*>& frame, const ClosedLoop& loop) {
               const dataset::DatasetRow row = RowOf(*frame[0], loop);
               if (virtual_) {
                 const TwinView& twin = *frame[0]->twin;
                 const int m = twin.overscan_px;
                 const cv::Rect central(m, m, twin.frame.rgb.cols - 2 * m, twin.frame.rgb.rows - 2 * m);
                 output.Write(V::kVirtual, twin.frame.rgb(central), row);
               }
               if (none) output.Write(V::kNoRegistration, frame[none_stage]->ar->ar_rgb, row);
               if (svr) output.Write(V::kSvr, frame[svr_stage]->ar->ar_rgb, row);
               if (enhanced) output.Write(V::kEnhancedSvr, frame[svr_stage]->ar->ar_rgb, row);
             });
  }
  // Enhanced SVR's background-changed frames: the physical world's look varied per episode.
  if (enhanced) {
    const auto extra = static_cast<std::uint64_t>(std::llround(static_cast<double>(config.samples) * config.enhanced_fraction));
    Stages stages;
    stages.synthesis.emplace_back(synthesis::WithSvrRegistration());
    const std::uint64_t base = output.frames(V::kEnhancedSvr);
    run_pass("appearance", 2, extra, stages, false, true, [&] { return output.frames(V::kEnhancedSvr) - base; },
             [&](const std::vector<const CameraSample*>& frame, const ClosedLoop& loop) {
               output.Write(V::kEnhancedSvr, frame[0]->ar->ar_rgb, RowOf(*frame[0], loop));
             });
  }
  // Real: the physical world's camera, the scenario without its agents.
  if (output.wants(V::kReal)) {
    Stages stages;
    stages.synthesis.emplace_back(std::nullopt);
    run_pass("no_agents", 3, config.samples, stages, true, false, [&] { return output.frames(V::kReal); },
             [&](const std::vector<const CameraSample*>& frame, const ClosedLoop& loop) {
               output.Write(V::kReal, frame[0]->real.rgb, RowOf(*frame[0], loop));
             });
  }
  report.elapsed_s = elapsed();
  output.Commit(report);
  return report;
}

}  // namespace svr::eval
