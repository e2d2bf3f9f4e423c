// `svr bag synthesis-deviation`: how far synthesis put the virtual objects from where the
// ground truth has them, in a recorded simulated run.
#pragma once

#include <string>

namespace svr::cli {

struct SynthesisDeviationCommand {
  std::string bag;              ///< bag folder or .db3 file
  int min_object_pixels = 50;   ///< an object counts where the virtual image shows this many of its pixels
};

/// For every /svr/synthesis/report in the bag (one per AR image), the object deviation OD of
/// docs/synthesis.md for each virtual object the paired virtual image shows (at least
/// min_object_pixels pixels of its instance in /svr/virtual/camera/instances):
///  - v_k: the object's box corners (/svr/virtual/obstacles, nearest stamp within 50 ms)
///    projected from the virtual camera's pose when it rendered (/svr/virtual/camera/pose at the
///    pair's virtual stamp);
///  - g_k: the same corners projected from the real camera's true pose, X_virtual_physical
///    (/svr/sim/ground_truth/virtual_from_real) times the true base pose at the real frame's
///    stamp (/svr/sim/ground_truth/odom, interpolated), i.e. where the ground truth has them;
///  - s_k = H v_k with the report's H_real_virtual.
/// Camera mount: the sim robot's (svr::sim::RobotCamera); intrinsics from
/// /svr/real/camera/camera_info (pinhole; the sim camera has no distortion), else the mount's.
/// Prints a table: OD mean and shares (< 5 %, > 10 %), split by the transform's source, the
/// same frames without registration (H = I), and why frames were not evaluated.
/// @return 0 when the table was printed (even if no object was in view); 1 when the bag has no
///         synthesis report or no ground truth (a real robot's bag) or cannot be read; 2 for
///         bad arguments (message on stderr).
int BagSynthesisDeviation(const SynthesisDeviationCommand& command);

}  // namespace svr::cli
