// Results of the DDS benchmark: statistics, the markdown table and the docs section.
#pragma once

#include "docs_section.h"
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dds_latency_transport.h"

namespace svr::bench {

/// One back-to-back burst as the subscriber saw it.
struct BurstResult {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;  ///< distinct samples
  std::int64_t span_ns = 0;    ///< first to last receive
  std::int64_t write_ns = 0;   ///< publisher: first write to the end of the last
  /// Samples/s at the subscriber: (received - 1) / span; 0 if fewer than 2 arrived.
  double Rate() const;
  /// Samples/s the publisher's write() calls took: sent / write time.
  double WriteRate() const;
};

/// What one subscriber process measured for one implementation, size and round.
struct RunResult {
  int round = 0;
  std::uint64_t sent = 0;                  ///< paced (latency) samples written
  std::uint64_t received = 0;              ///< distinct paced samples received
  std::vector<std::int64_t> latencies_ns;  ///< one-way, one per received paced sample
  std::vector<BurstResult> bursts;         ///< the throughput phase
  std::uint64_t write_failures = 0;        ///< Write() returned false, both phases
  double P50Ms() const;
};

/// All rounds of one implementation at one size.
struct ConfigResult {
  Impl impl = Impl::kWrapper;
  std::size_t bytes = 0;  ///< serialized sample size, encapsulation included
  std::vector<RunResult> runs;

  std::uint64_t Sent() const;
  std::uint64_t Received() const;
  std::uint64_t BurstSent() const;
  std::uint64_t BurstReceived() const;
  std::uint64_t WriteFailures() const;
  /// Nearest-rank percentile (0 < p <= 100) over every round's latencies, in ms; NaN if none.
  double LatencyMs(double percentile) const;
  /// Median over every burst of every round of the back-to-back samples/s: robust to the
  /// bursts the shared machine's scheduling spoils.
  double Rate() const;
  double MegabytesPerSecond() const { return Rate() * static_cast<double>(bytes) / 1e6; }
  /// Slowest and fastest burst (samples/s at the subscriber).
  double MinRate() const;
  double MaxRate() const;
  /// Median over every burst of the publisher's write() rate.
  double WriteRate() const;
};

/// "1 KiB", "100 KiB", "1 MiB" for whole KiB/MiB, else "1500 B".
std::string SizeLabel(std::size_t bytes);

/// How the table was produced, for the docs section.
struct RunInfo {
  std::string command;  ///< the command line, shell-quoted
  std::string date;     ///< UTC
  int nproc = 0;
  int rounds = 0;
  int count = 0;  ///< paced samples per round
  double rate_hz = 0;
  int bursts = 0;  ///< per round
  int burst_count = 0;
  double burst_seconds = 0;
  int domain = 0;
};

/// The per-size table with one wrapper/bare ratio row per size. @p results holds both
/// implementations of every size, in the order of @p sizes.
std::string ResultTable(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes);
/// p50 of every round and rate of every burst, to judge the machine's noise.
std::string RoundTable(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes);
/// One sentence per size on the DESIGN target (wrapper under 10 % extra cost).
std::string TargetVerdict(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes);

/// The complete "## DDS transport" section (heading included, ends with a newline).
std::string DocsSection(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes,
                        const RunInfo& info);


}  // namespace svr::bench
