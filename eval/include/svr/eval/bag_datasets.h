#pragma once

// `svr dataset synthesize`: the image datasets of Table II made offline from one recorded bag
// (DESIGN.md "Learning"): the synthesis core re-run over the bag's real camera and the virtual
// world's renders with each registration setting, so the variants differ only in
// registration. This is how a real robot's drive becomes training data; `svr dataset build`
// (dataset_builder.h) makes the same variants from drives in the loop harness.
//
//   real             the bag's real camera frames (every labelled one)
//   virtual          the virtual world's render paired with each real frame, overscan cropped
//   no_registration  the synthesis core with matcher none: agents pasted without registration
//   svr              the synthesis core with NC + MAAF
//
// Pairing, object ids, MAAF's action and the camera follow the synthesis service (the same
// SynthesisNodeConfig, the same ApproximateTimePairer, VirtualFrameJoiner and
// DriveActionLatch); labels follow `svr bag export` (dataset::LabelTracker: the latest drive
// command, speed and pose received at or before the real frame, none older than max_age_s).
// Frames are read in the bag's receive order; nothing is composited with a stale partner.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "svr/dataset/label_tracker.h"
#include "svr/eval/dataset_builder.h"
#include "svr/synthesis/frame_pairer.h"
#include "svr/synthesis/synthesis_node_config.h"

namespace svr::eval {

struct BagSynthesisOptions {
  std::string bag;         ///< bag folder or .db3 file
  std::string output_dir;  ///< must not exist or be an empty folder
  /// Any of real, virtual, no_registration, svr (enhanced SVR needs the simulator: `dataset build`).
  std::vector<DatasetVariant> variants{DatasetVariant::kReal, DatasetVariant::kVirtual,
                                       DatasetVariant::kNoRegistration, DatasetVariant::kSvr};
  /// The synthesis service's configuration (deploy/config/synthesis.yaml): camera mount,
  /// pairing, object source, speed source, depth warp. The matcher and motion filter are set
  /// per variant; everything else is used as the service uses it.
  synthesis::SynthesisNodeConfig synthesis;
  double max_age_s = 0.2;  ///< labels older than this leave a frame out (svr bag export's)
  dataset::ExportTopics topics;
  int png_compression = 1;
  std::uint64_t progress_every = 100;  ///< real frames between progress calls (0 = never)

  /// @throws std::invalid_argument naming the field and its value.
  void Validate() const;
};

struct BagSynthesisStats {
  std::map<DatasetVariant, VariantCounts> variants;
  std::uint64_t real_frames = 0;     ///< real camera images read
  std::uint64_t virtual_frames = 0;  ///< complete virtual frames (image + instances [+ depth])
  synthesis::PairingCounts pairing;
  std::array<std::uint64_t, dataset::kSkipReasonCount> unlabelled{};  ///< frames without fresh labels, by reason
  std::uint64_t rejected_images = 0;  ///< undecodable, wrong encoding or size (counted, skipped)
  std::uint64_t decode_failures = 0;  ///< side-topic messages that did not decode
  std::map<DatasetVariant, std::uint64_t> synthesis_failed;  ///< pairs the synthesis core refused
  double elapsed_s = 0;
};

/// Called every options.progress_every real frames with the stats so far and the share of
/// the bag's selected messages read (0-1).
using BagSynthesisProgress = std::function<void(const BagSynthesisStats& stats, double fraction)>;

/// Writes the variants (see the file comment) into output_dir/<variant>/ with their
/// manifests, and output_dir/manifest.yaml.
/// @throws std::invalid_argument from Validate(), for a bag without the real image, the
///   virtual image or the virtual instances (naming the image topics it has), a topic of
///   another type than expected, or an output folder that is not empty; nothing is written
///   before these checks. std::runtime_error naming the path when the bag cannot be read or a
///   file cannot be written.
BagSynthesisStats SynthesizeBagDatasets(const BagSynthesisOptions& options, const BagSynthesisProgress& progress = {});

}  // namespace svr::eval
