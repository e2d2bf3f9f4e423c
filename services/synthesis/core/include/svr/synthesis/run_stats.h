#pragma once

// The counters of a synthesis run: what was composited, skipped, dropped and saved since the
// start, as the node's progress log, its SynthesisReport and its final summary show them.

#include <cstdint>
#include <string>

#include "svr/synthesis/frame_pairer.h"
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

/// Keeps a SynthesisRunStats as events come; not thread-safe (the node guards it).
class RunStatsRecorder {
 public:
  /// Counts one dropped input. @returns true if this one should be logged (base::WorthALogLine:
  /// a steady stream of them would drown the log).
  bool AddRejected();
  /// Counts @p pairs pairs superseded before the worker took them.
  void AddSkippedBusy(std::uint64_t pairs) { stats_.skipped_busy += pairs; }
  void AddFailed() { ++stats_.failed; }
  /// Counts an AR frame composited with @p report (a fallback if IsFallback(its source); its
  /// total time into the mean). @returns the frame's number, from 1.
  std::uint64_t AddComposited(const SynthesisReport& report);
  void AddSaved() { ++stats_.saved; }

  /// Inputs dropped so far.
  std::uint64_t rejected_input() const { return stats_.rejected_input; }

  /// The counters with @p pairing and the mean time per composited frame (0 before the first).
  SynthesisRunStats Snapshot(const PairingCounts& pairing) const;

 private:
  SynthesisRunStats stats_;
  double total_ms_sum_ = 0;
};

/// The node's progress line: "synthesis: AR frames 12 (1 with a fallback transform) | paired 13
/// | unpaired real 0 virtual 1 | skipped busy 1 | rejected 0 | failed 0 | mean 21.4 ms".
std::string ProgressLine(const SynthesisRunStats& stats);

}  // namespace svr::synthesis
