#pragma once

// The synthesis service's DDS side (DESIGN.md "DVSN"): real camera frames and the virtual
// world's renders of the same instants in, paired by stamp (ApproximateTimePairer), each pair
// through svr::synthesis::Synthesizer, and out the AR image (the real frame's header) and a
// SynthesisReport per AR frame. The latest drive status (applied steer) and speed feed MAAF.
//
// The matcher may be slower than the camera: pairs go to one worker through a slot that holds
// only the newest, so a pair superseded while the worker is busy is counted (skipped_busy)
// and never composited late. A frame without a virtual partner within pairing.max_offset_s is
// counted (unpaired_real) and not composited.
//
// Configuration: SynthesisNodeConfig (svr/synthesis/synthesis_node_config.h, the YAML keys there).

#include <atomic>
#include <memory>

#include "svr/dds/node.h"
#include "svr/synthesis/run_stats.h"
#include "svr/synthesis/synthesis_node_config.h"

namespace svr::synthesis {

class SynthesisNode {
 public:
  /// Creates every endpoint and the worker thread, and config.save_dir if it is set.
  /// @throws std::invalid_argument for a config the pairer, the Synthesizer or the
  ///         DriveActionLatch refuses, save_every < 1 with a save_dir, or a save_dir that
  ///         cannot be created (naming it); DdsError.
  SynthesisNode(dds::Node& node, const SynthesisNodeConfig& config);
  ~SynthesisNode();
  SynthesisNode(const SynthesisNode&) = delete;
  SynthesisNode& operator=(const SynthesisNode&) = delete;

  /// Logs progress until @p stop (the work happens in the subscriptions and the worker).
  void Run(const std::atomic<bool>& stop);
  SynthesisRunStats Stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::synthesis
