// `svr world render` and `svr world scenario`: pictures of the world engine for people.
#pragma once

#include <optional>
#include <string>

namespace svr::cli {

struct RenderOptions {
  std::string world_path;
  std::string physical_path;  ///< perturbation; empty = twin only
  double x = 0, y = 0, yaw_deg = 0;  ///< base pose in the twin's frame
  int width = 640;
  int height = 480;
  std::string out_dir = "out/world";
};

struct ScenarioOptions {
  std::string scenario_path;
  std::string out_dir = "out/scenario";
  double frame_period_s = 1.0;  ///< one saved frame per this much scenario time
  int strip_frames = 6;         ///< frames in the animated strip
  bool camera = true;           ///< also save the ego camera's view per frame
  double observation_delay_s = 0;  ///< the expert sees the world this late (eval::PolicyDelay)
  int decide_every = 1;            ///< and decides every this many control periods
};

/// Camera views (RGB, depth, instances) of the twin and, if given, the physical world from
/// the same physical spot, and a top-down map with a lidar scan. Returns the exit code.
int WorldRender(const RenderOptions& options);

/// Runs a scenario in the loop harness (svr::eval::ClosedLoop) with the expert driver and saves
/// a frame sequence, a strip, and a summary (events, collisions, the expert's outcome).
/// Returns the exit code.
int WorldScenario(const ScenarioOptions& options);

}  // namespace svr::cli
