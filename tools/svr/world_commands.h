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
  /// Also render the twin with a vehicle and a pedestrian agent ahead of the base
  /// (<world>_agents_rgb.png, <world>_agents_instances.png), in these liveries.
  bool agents = false;
  std::string vehicle_livery = "red";
  std::string pedestrian_livery = "blue_jeans";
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
/// the same physical spot, a top-down map with a lidar scan and, with options.agents, the
/// twin with two agents. Prints each camera frame's render time. Returns the exit code.
/// @throws std::invalid_argument for a livery name its kind does not have.
int WorldRender(const RenderOptions& options);

/// Runs a scenario in the loop harness (svr::eval::ClosedLoop) with the expert driver and saves
/// a frame sequence, a strip, and a summary (events, collisions, the expert's outcome).
/// With physical agents (`physical: true` in the file) each camera frame also comes as
/// `frame_NNN_physical_vs_twin.png`: the physical world's camera beside the twin's, which
/// does not draw them. Returns the exit code.
int WorldScenario(const ScenarioOptions& options);

}  // namespace svr::cli
