// `svr dataset build`: the CIL training datasets of Table II from drives in the loop harness.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace svr::cli {

struct DatasetBuildCommand {
  std::string output;
  std::vector<std::string> scenarios;  ///< empty = kDefaultDatasetScenarios
  std::vector<std::string> variants;   ///< empty = all five
  std::uint64_t samples = 7000;
  std::uint64_t seed = 1;
  double frame_rate_hz = 10;
  double enhanced_fraction = 0.04;
  double pose_error_position_m = 0.03;
  double pose_error_yaw_deg = 1.5;
  bool steering_noise = true;
  bool stop_and_go = true;
  bool expert_obeys_lights = false;
};

struct DatasetSynthesizeCommand {
  std::string bag;
  std::string output;
  std::vector<std::string> variants;  ///< empty = real, virtual, no_registration, svr
  std::string synthesis_config = "deploy/config/synthesis.yaml";  ///< "" = the service's defaults
  double max_age_s = 0.2;
};

/// The shipped routes with turns (Table II's two target routes) and the paper's three
/// adversarial scenarios, relative to the source tree (the folder `svr` runs in).
inline const std::vector<std::string> kDefaultDatasetScenarios = {
    "deploy/scenarios/turns.yaml", "deploy/scenarios/turns_east.yaml", "deploy/scenarios/cut_in.yaml",
    "deploy/scenarios/car_following.yaml", "deploy/scenarios/red_light.yaml"};

/// Builds the datasets (eval::BuildDatasets) with progress on stderr and a summary per variant
/// on stdout. @return 0 on success, 2 for bad arguments or scenarios (nothing written), 1 when
/// a drive or a write fails.
int DatasetBuild(const DatasetBuildCommand& command);

/// The variants offline from a bag (eval::SynthesizeBagDatasets), progress on stderr, a
/// summary on stdout. @return 0 when every variant has frames, 2 for bad arguments, a bag
/// without the topics or a broken synthesis config (nothing written), 1 otherwise.
int DatasetSynthesize(const DatasetSynthesizeCommand& command);

}  // namespace svr::cli
