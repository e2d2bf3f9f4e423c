// `svr bag plot-trajectory`: a recorded closed-loop run seen from above. `svr plot-runs`: the
// traces of closed-loop evaluation runs (svr_bench_policy --trace-dir) seen from above.
#pragma once

#include <string>
#include <vector>

namespace svr::cli {

struct PlotTrajectoryCommand {
  std::string bag;                ///< bag folder or .db3 file
  std::string world;              ///< the virtual world file the run used (deploy/worlds/...)
  std::string out;                ///< PNG to write
  double pixels_per_metre = 80;   ///< (0, 400]
  double margin_m = 1.0;          ///< around the paths, >= 0
};

/// Draws the virtual world from above (DrawTopDown) with, in its frame:
///  - the robot's true path: /svr/sim/ground_truth/odom (physical world frame) mapped by the
///    sim's true X_virtual_physical (/svr/sim/ground_truth/virtual_from_real); not drawn when
///    the bag lacks that transform (a real robot has no ground truth);
///  - the twin's path, /svr/coloc/virtual_odom (colocation's, or the passthrough's, pose);
///  - every virtual agent's path and last footprint, /svr/virtual/obstacles.
/// Prints per path what was drawn and the twin's 2-D position gap to the true pose (nearest
/// header stamp within 10 ms). Messages that do not decode are counted and skipped.
/// @return 0 when the PNG was written; 1 when the bag has no pose to draw or a file cannot be
///         read or written; 2 for bad arguments: a missing bag or world, an option out of
///         range, or a world other than the one the bag's scenario ran on (each with a message
///         on stderr).
int BagPlotTrajectory(const PlotTrajectoryCommand& command);

struct PlotRunsCommand {
  std::vector<std::string> traces;  ///< CSV files (svr_bench_policy --trace-dir)
  std::string world;                ///< the virtual world file the runs drove in
  std::string out;                  ///< PNG to write
  double pixels_per_metre = 60;     ///< (0, 400]
};

/// Draws the world from above with one path per trace file, each in its own colour, broken
/// where an intervention or missed turn put the ego elsewhere (a cross marks where it was
/// picked up);
/// the legend names each file with its progress and put-backs.
/// @return 0 when written; 2 for a missing world, a trace that is missing or not a trace CSV
///   (header, field count, numbers), or an option out of range; 1 when the PNG cannot be written.
int PlotRuns(const PlotRunsCommand& command);

}  // namespace svr::cli
