#pragma once

// `svr dataset build`: the training datasets of the paper's Experiment 3 (Table II) collected in
// the loop harness, the expert driving with CIL's steering noise (the expert's own command is
// the label; NoisySteeringPolicy):
//
//   real             the physical world's camera, driving with no agents at all
//   virtual          the twin's camera with the virtual agents (the overscan cropped away)
//   no_registration  AR images: the twin's agents composited without registration
//   svr              AR images registered by NC + MAAF
//   enhanced_svr     svr plus enhanced_fraction x samples background-changed frames: drives in
//                    a physical world whose look VaryAppearance changed, composited as svr
//
// virtual, no_registration and svr come from the same drives and the same twin renders, frame
// by frame, so they differ only in what registration does. The twin is rendered from the true
// pose with TwinPoseError added: the misalignment a colocation estimate and the render's
// latency leave, which registration is there to remove. Every episode's scenario is varied by
// VaryScenario with its own seed; scenarios are taken in turn, and an episode ends after its
// scenario's duration or samples / scenarios frames, so that a small dataset still holds
// every scenario.
//
// Output: <output_dir>/<variant>/ in svr/dataset/dataset_writer.h's layout (dataset.yaml is
// the variant's manifest: counts per command and scenario, episodes with their seeds, the
// content hash) and <output_dir>/manifest.yaml over all of them. Frames are written while
// the robot drives (not during its rest); one sample per camera frame.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "svr/eval/data_variation.h"
#include "svr/eval/steering_noise.h"
#include "svr/eval/stop_and_go.h"

namespace svr::eval {

enum class DatasetVariant : std::uint8_t { kReal, kVirtual, kNoRegistration, kSvr, kEnhancedSvr };
inline constexpr std::array<DatasetVariant, 5> kDatasetVariants = {
    DatasetVariant::kReal, DatasetVariant::kVirtual, DatasetVariant::kNoRegistration, DatasetVariant::kSvr,
    DatasetVariant::kEnhancedSvr};

/// "real", "virtual", "no_registration", "svr", "enhanced_svr": the folder names.
const char* VariantName(DatasetVariant variant);
/// The variant called @p name; nullopt for another name.
std::optional<DatasetVariant> VariantFromName(const std::string& name);

struct DatasetBuildConfig {
  std::string output_dir;  ///< must not exist or be an empty folder
  /// Scenario files, driven in turn (episode k drives scenarios[k % size]).
  std::vector<std::string> scenarios;
  std::vector<DatasetVariant> variants{kDatasetVariants.begin(), kDatasetVariants.end()};
  std::uint64_t samples = 7000;     ///< per variant, >= 1 (the paper: 7 000)
  double enhanced_fraction = 0.04;  ///< extra background-changed frames / samples, [0, 0.05)
  double frame_rate_hz = 10;        ///< the camera's rate, one sample per frame, (0, 30]
  double rest_s = 0.5;              ///< the robot first stands braked; no frames kept, [0, 10]
  double max_episode_s = 0;         ///< an episode's drive, s; 0 = the scenario's duration
  std::uint64_t seed = 1;
  SteeringNoiseConfig steering_noise;  ///< its seed is replaced by each episode's
  StopAndGoConfig stop_and_go;         ///< its seed is replaced by each episode's
  /// Whether the expert stops for traffic lights. Off by default, as in CIL (Codevilla et al.
  /// 2018 leave lights out): at the stop line the near-side light is out of the camera's view,
  /// so the label "stand braked" would follow from nothing the network sees, and it learns to
  /// stop at that junction whatever the light (LoopConfig::driver_sees_lights). The expert
  /// still yields to every road user, lights or not.
  bool expert_obeys_lights = false;
  ScenarioVariation scenario_variation;
  AppearanceVariation appearance_variation;
  TwinPoseErrorConfig twin_pose_error;
  int png_compression = 1;  ///< zlib level 0-9

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

/// What one drive of the builder did.
struct EpisodeRecord {
  std::uint64_t index = 0;  ///< in the order driven
  std::string pass;         ///< "obstacles" | "appearance" | "no_agents"
  std::string scenario;     ///< its name
  std::string scenario_path;
  std::uint64_t seed = 0;   ///< of its variation, steering noise and pose error
  std::uint64_t frames = 0; ///< samples it gave each variant of its pass
  double drive_s = 0;       ///< loop time driven (rest excluded)
  bool passed = false;      ///< scenario::EpisodeOutcome::passed
  int collisions = 0;
  int road_exits = 0;
};

struct VariantCounts {
  std::uint64_t frames = 0;
  std::array<std::uint64_t, 4> per_command{};       ///< by scenario::HighLevelCommand 0..3
  std::map<std::string, std::uint64_t> per_scenario;
  std::string content_hash;                        ///< DatasetWriter::ContentHash()
};

struct DatasetBuildReport {
  std::map<DatasetVariant, VariantCounts> variants;
  std::vector<EpisodeRecord> episodes;
  double elapsed_s = 0;  ///< wall time
};

/// After each episode: the record, the samples written so far and wanted in its pass, and the
/// wall time since the pass began.
using DatasetBuildProgress = std::function<void(const EpisodeRecord& episode, std::uint64_t pass_done,
                                                std::uint64_t pass_total, double elapsed_s)>;

/// Builds every requested variant (see the file comment).
/// @throws std::invalid_argument from Validate() or for an output folder that is not empty,
///   before anything is written; svr::ConfigError from the scenario and world loaders;
///   std::runtime_error naming the file that cannot be written, or when an episode gives no
///   frame (a scenario whose drive is shorter than its rest, say).
DatasetBuildReport BuildDatasets(const DatasetBuildConfig& config, const DatasetBuildProgress& progress = {});

}  // namespace svr::eval
