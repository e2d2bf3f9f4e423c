// `svr cil ...`: tools on a trained CIL network (common/cil). `svr cil grad-cam`: the Grad-CAM
// overlay of one camera image (svr/cil/grad_cam.h). `svr cil evaluate`: the network against the
// labels of dataset folders, per command and at standstill, offline.
#pragma once

#include <string>
#include <vector>

namespace svr::cli {

struct GradCamCommand {
  std::string model;              ///< model.pt (with its side file model.pt.json)
  std::string image;              ///< 320 x 240 camera image (PNG), read with cv::imread (BGR)
  double speed_mps = 0.0;         ///< measured speed fed to the network
  std::string command = "follow"; ///< follow | left | right | straight: the branch
  std::string target = "brake";   ///< brake | throttle | steer (|steer|)
  int layer = 6;                  ///< convolution 1..8 (GradCamConfig::conv)
  std::string out;                ///< PNG to write: the overlay
};

/// The command names --command accepts, in branch order.
std::vector<std::string> GradCamCommandNames();

/// Writes the Grad-CAM overlay of @p command's image to command.out and prints the target's
/// value and the map's peak on stdout.
/// @return 0 when written; 2 for a model that cannot be loaded, an image that is missing, does
///   not decode or is not 320 x 240, or an unknown command, target or layer; 1 when the output
///   cannot be written.
int CilGradCam(const GradCamCommand& command);

struct EvaluateCommand {
  std::string model;                 ///< model.pt (with its side file model.pt.json)
  std::vector<std::string> datasets;  ///< folders as svr train takes them
};

/// Prints, per command and for the frames at standstill (speed < 0.05 m/s), the mean label
/// against the network's mean output (before post-processing), the mean absolute errors, how
/// often the post-processed action would press throttle where the expert did, and the speed
/// branch's error.
/// @return 0; 2 for a model or dataset that cannot be loaded.
int CilEvaluate(const EvaluateCommand& command);

}  // namespace svr::cli
