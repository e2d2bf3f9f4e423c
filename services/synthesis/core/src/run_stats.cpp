#include "svr/synthesis/run_stats.h"

#include "svr/base/log_throttle.h"

#include <iomanip>
#include <sstream>

namespace svr::synthesis {

bool RunStatsRecorder::AddRejected() {
  ++stats_.rejected_input;
  return base::WorthALogLine(stats_.rejected_input);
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

std::string ProgressLine(const SynthesisRunStats& s) {
  std::ostringstream line;
  line << "synthesis: AR frames " << s.composited << " (" << s.fallbacks << " with a fallback transform) | paired "
       << s.pairing.paired << " | unpaired real " << s.pairing.unpaired_real << " virtual "
       << s.pairing.unpaired_virtual << " | skipped busy " << s.skipped_busy << " | rejected " << s.rejected_input
       << " | failed " << s.failed << " | mean " << std::fixed << std::setprecision(1) << s.mean_total_ms << " ms";
  return line.str();
}

}  // namespace svr::synthesis
