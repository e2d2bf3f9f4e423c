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
#include <cstdint>
#include <memory>

#include "svr/dds/node.h"
#include "svr/synthesis/frame_pairer.h"
#include "svr/synthesis/synthesis_node_config.h"
#include "svr/synthesis/synthesizer.h"

namespace svr::synthesis {

/// Counters since start (also in every SynthesisReport).
struct SynthesisRunStats {
  PairingCounts pairing;
  std::uint64_t composited = 0;      ///< AR images published
  std::uint64_t skipped_busy = 0;    ///< pairs superseded by a newer one while the worker was busy
  std::uint64_t rejected_input = 0;  ///< frames with a wrong encoding or size, dropped
  std::uint64_t failed = 0;          ///< pairs the core threw on
  std::uint64_t fallbacks = 0;       ///< AR frames composited with a fallback transform
  std::uint64_t saved = 0;           ///< AR frames written to save_dir (with their real frames)
  double mean_total_ms = 0;          ///< of the composited frames
};

class SynthesisNode {
 public:
  /// Creates every endpoint and the worker thread, and config.save_dir if it is set.
  /// @throws std::invalid_argument for save_every < 1 with a save_dir, or a save_dir that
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
