#include "svr/synthesis/run_stats.h"

namespace svr::synthesis {

bool RunStatsRecorder::AddRejected() {
  ++stats_.rejected_input;
  return stats_.rejected_input == 1 || stats_.rejected_input % kRejectionLogEvery == 0;
}

std::uint64_t RunStatsRecorder::AddComposited(const SynthesisReport& report) {
  if (IsFallback(report.transform_source)) ++stats_.fallbacks;
  total_ms_sum_ += report.times.total_ms;
  return ++stats_.composited;
}

SynthesisRunStats RunStatsRecorder::Snapshot(const PairingCounts& pairing) const {
  SynthesisRunStats stats = stats_;
  stats.pairing = pairing;
  stats.mean_total_ms = stats.composited > 0 ? total_ms_sum_ / static_cast<double>(stats.composited) : 0.0;
  return stats;
}

}  // namespace svr::synthesis
