#include "dds_latency_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <fastrtps/config.h>

namespace svr::bench {

namespace {

constexpr const char* kSectionHeading = "## DDS transport";
// DESIGN target: the wrapper costs under 10 % extra (latency, and time per message).
constexpr double kOverheadTarget = 1.10;

std::string Format(const char* format, double value) {
  if (std::isnan(value)) return "–";
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string Ms(double ms) {
  if (std::isnan(ms)) return "–";
  return Format(ms < 1.0 ? "%.3f" : ms < 10.0 ? "%.2f" : "%.1f", ms);
}

std::string Ratio(double ratio) { return Format("%.2f×", ratio); }

std::string Percent(double fraction) { return Format("%+.1f %%", fraction * 100.0); }

const ConfigResult& Find(const std::vector<ConfigResult>& results, Impl impl, std::size_t bytes) {
  for (const auto& result : results) {
    if (result.impl == impl && result.bytes == bytes) return result;
  }
  throw std::logic_error("no result for " + std::string(ImplName(impl)) + " at " + std::to_string(bytes) + " bytes");
}

double NearestRankMs(std::vector<std::int64_t> values, double percentile) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(percentile / 100.0 * static_cast<double>(values.size())));
  const std::size_t index = std::clamp<std::size_t>(rank, 1, values.size()) - 1;
  return static_cast<double>(values[index]) / 1e6;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t middle = values.size() / 2;
  return values.size() % 2 == 1 ? values[middle] : 0.5 * (values[middle - 1] + values[middle]);
}

template <class Value>
std::vector<double> PerBurst(const ConfigResult& result, Value value) {
  std::vector<double> values;
  for (const auto& run : result.runs) {
    for (const auto& burst : run.bursts) values.push_back(value(burst));
  }
  return values;
}

std::string Fraction(std::uint64_t part, std::uint64_t whole) {
  return std::to_string(part) + "/" + std::to_string(whole);
}

}  // namespace

double BurstResult::Rate() const {
  if (received < 2 || span_ns <= 0) return 0.0;
  return static_cast<double>(received - 1) * 1e9 / static_cast<double>(span_ns);
}

double BurstResult::WriteRate() const {
  if (sent == 0 || write_ns <= 0) return 0.0;
  return static_cast<double>(sent) * 1e9 / static_cast<double>(write_ns);
}

double RunResult::P50Ms() const { return NearestRankMs(latencies_ns, 50.0); }

std::uint64_t ConfigResult::Sent() const {
  std::uint64_t total = 0;
  for (const auto& run : runs) total += run.sent;
  return total;
}

std::uint64_t ConfigResult::Received() const {
  std::uint64_t total = 0;
  for (const auto& run : runs) total += run.received;
  return total;
}

std::uint64_t ConfigResult::BurstSent() const {
  std::uint64_t total = 0;
  for (const auto& run : runs) {
    for (const auto& burst : run.bursts) total += burst.sent;
  }
  return total;
}

std::uint64_t ConfigResult::BurstReceived() const {
  std::uint64_t total = 0;
  for (const auto& run : runs) {
    for (const auto& burst : run.bursts) total += burst.received;
  }
  return total;
}

std::uint64_t ConfigResult::WriteFailures() const {
  std::uint64_t total = 0;
  for (const auto& run : runs) total += run.write_failures;
  return total;
}

double ConfigResult::LatencyMs(double percentile) const {
  std::vector<std::int64_t> all;
  for (const auto& run : runs) all.insert(all.end(), run.latencies_ns.begin(), run.latencies_ns.end());
  return NearestRankMs(std::move(all), percentile);
}

double ConfigResult::Rate() const {
  return Median(PerBurst(*this, [](const BurstResult& burst) { return burst.Rate(); }));
}

double ConfigResult::MinRate() const {
  const auto rates = PerBurst(*this, [](const BurstResult& burst) { return burst.Rate(); });
  return rates.empty() ? 0.0 : *std::min_element(rates.begin(), rates.end());
}

double ConfigResult::MaxRate() const {
  const auto rates = PerBurst(*this, [](const BurstResult& burst) { return burst.Rate(); });
  return rates.empty() ? 0.0 : *std::max_element(rates.begin(), rates.end());
}

double ConfigResult::WriteRate() const {
  return Median(PerBurst(*this, [](const BurstResult& burst) { return burst.WriteRate(); }));
}

std::string SizeLabel(std::size_t bytes) {
  constexpr std::size_t kKiB = 1024;
  constexpr std::size_t kMiB = 1024 * 1024;
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  return std::to_string(bytes) + " B";
}

std::string ResultTable(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes) {
  std::ostringstream out;
  out << "| payload | impl | received/sent | latency p50 ms | p99 ms | max ms | throughput msg/s | MB/s |"
         " back-to-back received/sent |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const std::size_t bytes : sizes) {
    for (const Impl impl : {Impl::kWrapper, Impl::kBare}) {
      const ConfigResult& r = Find(results, impl, bytes);
      out << "| " << SizeLabel(bytes) << " | " << ImplName(impl) << " | " << Fraction(r.Received(), r.Sent()) << " | "
          << Ms(r.LatencyMs(50)) << " | " << Ms(r.LatencyMs(99)) << " | " << Ms(r.LatencyMs(100)) << " | "
          << Format("%.0f", r.Rate()) << " | " << Format("%.1f", r.MegabytesPerSecond()) << " | "
          << Fraction(r.BurstReceived(), r.BurstSent()) << " |\n";
    }
    const ConfigResult& wrapper = Find(results, Impl::kWrapper, bytes);
    const ConfigResult& bare = Find(results, Impl::kBare, bytes);
    out << "| " << SizeLabel(bytes) << " | **wrapper overhead** (wrapper/bare) |  | "
        << Ratio(wrapper.LatencyMs(50) / bare.LatencyMs(50)) << " | – | – | " << Ratio(wrapper.Rate() / bare.Rate())
        << " | – |  |\n";
  }
  return out.str();
}

std::string RoundTable(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes) {
  std::ostringstream out;
  out << "| payload | impl | p50 ms per round | throughput msg/s per burst, rounds separated by ; |"
         " write() msg/s, median |\n"
         "|---|---|---|---|---|\n";
  for (const std::size_t bytes : sizes) {
    for (const Impl impl : {Impl::kWrapper, Impl::kBare}) {
      const ConfigResult& r = Find(results, impl, bytes);
      std::string p50s;
      std::string rates;
      for (const auto& run : r.runs) {
        p50s += (p50s.empty() ? "" : ", ") + Ms(run.P50Ms());
        std::string burst_rates;
        for (const auto& burst : run.bursts) {
          burst_rates += (burst_rates.empty() ? "" : ", ") + Format("%.0f", burst.Rate());
        }
        rates += (rates.empty() ? "" : "; ") + burst_rates;
      }
      out << "| " << SizeLabel(bytes) << " | " << ImplName(impl) << " | " << p50s << " | " << rates << " | "
          << Format("%.0f", r.WriteRate()) << " |\n";
    }
  }
  return out.str();
}

std::string TargetVerdict(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes) {
  // A ratio over the target counts only if the two implementations' rounds (or bursts) do not
  // overlap: on a shared machine one implementation varies by more than 10 % from run to run.
  const auto judge = [](double time_ratio, const std::vector<double>& wrapper, const std::vector<double>& bare,
                        const char* unit, int decimals) {
    const auto [w_min, w_max] = std::minmax_element(wrapper.begin(), wrapper.end());
    const auto [b_min, b_max] = std::minmax_element(bare.begin(), bare.end());
    const char* format = decimals == 0 ? "%.0f" : "%.3f";
    const auto range = [format](double low, double high) {
      return low == high ? Format(format, low) : Format(format, low) + "–" + Format(format, high);
    };
    std::string text = Percent(time_ratio - 1.0) + " (wrapper " + range(*w_min, *w_max) + ", bare " +
                       range(*b_min, *b_max) + " " + unit + "): ";
    if (time_ratio <= kOverheadTarget) {
      text += "within 10 %";
    } else if (wrapper.size() < 2 || bare.size() < 2) {
      text += "**over 10 %**, with one value each no spread to judge it by";
    } else if (*w_min <= *b_max && *b_min <= *w_max) {
      text += "over 10 %, but the two ranges overlap";
    } else {
      // Chance that n and m values of one distribution fall apart: 2 / C(n + m, n).
      double combinations = 1;
      for (std::size_t i = 1; i <= wrapper.size(); ++i) {
        combinations = combinations * static_cast<double>(bare.size() + i) / static_cast<double>(i);
      }
      text += "**over 10 %**, ranges apart (by chance 1 in " + Format("%.0f", combinations / 2) + " if equal)";
    }
    return text;
  };
  std::ostringstream out;
  for (const std::size_t bytes : sizes) {
    const ConfigResult& wrapper = Find(results, Impl::kWrapper, bytes);
    const ConfigResult& bare = Find(results, Impl::kBare, bytes);
    const auto round_p50s = [](const ConfigResult& result) {
      std::vector<double> values;
      for (const auto& run : result.runs) values.push_back(run.P50Ms());
      return values;
    };
    const auto burst_rates = [](const ConfigResult& result) {
      return PerBurst(result, [](const BurstResult& burst) { return burst.Rate(); });
    };
    // Time per message: bare rate / wrapper rate.
    out << "- " << SizeLabel(bytes) << ": p50 latency "
        << judge(wrapper.LatencyMs(50) / bare.LatencyMs(50), round_p50s(wrapper), round_p50s(bare),
                 "ms p50 per round", 3)
        << "; back-to-back time per delivered message "
        << judge(bare.Rate() / wrapper.Rate(), burst_rates(wrapper), burst_rates(bare), "msg/s per burst", 0)
        << "; back-to-back time per write() call " << Percent(bare.WriteRate() / wrapper.WriteRate() - 1.0) << ".\n";
  }
  return out.str();
}

std::string DocsSection(const std::vector<ConfigResult>& results, const std::vector<std::size_t>& sizes,
                        const RunInfo& info) {
  std::ostringstream out;
  out << kSectionHeading << "\n\n"
      << "One-way latency and throughput of `sensor_msgs/PointCloud2` samples between two processes on one "
         "machine, for our wrapper (`svr::dds::Node`, `CreatePublisher` / `CreateSubscription` with "
         "`TopicQos::Sensor().WithReliable()`: reliable, volatile, keep-last 5) and for a bare Fast DDS "
      << FASTRTPS_VERSION_STR
      << " DataWriter/DataReader with the same participant transports (shared memory with a 16 MiB segment and "
         "4 MiB maximum message, plus UDPv4; builtin transports off) and the same endpoint QoS (reliable, "
         "volatile, keep-last 5, writer heartbeat every 100 ms, data sharing off). The difference between the "
         "two rows of a size is the wrapper's own cost.\n\n"
      << "Command: `" << info.command << "` (from the repository root) on " << info.date << ", `nproc` = "
      << info.nproc << ".\n\n"
      << ResultTable(results, sizes) << "\n"
      << "DESIGN target: the wrapper costs under 10 % extra. Measured in this run:\n\n"
      << TargetVerdict(results, sizes) << "\n"
      << "How it is measured (`benchmarks/dds_latency.cpp`):\n\n"
      << "- The program re-executes itself (`/proc/self/exe --role subscriber`) for the subscriber, one "
         "subscriber process per implementation, size and round, on a private domain (" << info.domain
      << " in this run). The publisher waits until both sides have matched.\n"
      << "- Latency: " << info.count << " samples per round at " << Format("%g", info.rate_hz)
      << " Hz, each stamped with CLOCK_MONOTONIC (shared by all processes of a machine) in `header.stamp` "
         "just before the write; the subscriber takes CLOCK_MONOTONIC as soon as the deserialized sample "
         "reaches user code. Latency = receive − send, so it includes serialization, transport and "
         "deserialization. Percentiles are nearest-rank over the samples of all rounds ("
      << info.rounds << " here); *received/sent* counts distinct samples. The first samples after matching "
         "are included.\n"
      << "- Throughput: then " << info.bursts << " bursts per round of samples back-to-back (no pacing), each "
      << Format("%g", info.burst_seconds) << " s long (at most " << info.burst_count
      << " samples), each timed at the subscriber from its first to its last receive; the table gives the "
         "median burst rate over all rounds; MB = 10^6 bytes of serialized sample. With keep-last 5 a writer "
         "that outruns the reader replaces samples not yet delivered, so *back-to-back received/sent* below "
         "100 % is the QoS at work, not an error; the paced phase must be lossless.\n"
      << "- Payload is the serialized size (CDR, 4-byte encapsulation included); the `data` field is sized to "
         "make it exact.\n"
      << "- Rounds alternate the order of the implementations per size and round (wrapper first, then bare "
         "first), so that drifting machine load hits both alike. The machine is shared and has "
      << info.nproc
      << " cores: read a difference between wrapper and bare against the round-to-round spread below before "
         "calling it the wrapper's cost.\n"
      << "- The wrapper's node also runs its 1 Hz heartbeat, which is part of its cost. "
         "FASTRTPS_DEFAULT_PROFILES_FILE and DEFAULT_FASTRTPS_PROFILES.xml are ignored (SKIP_DEFAULT_XML_FILE=1), "
         "so both sides use the QoS above.\n\n"
      << "Round to round:\n\n"
      << RoundTable(results, sizes);
  return out.str();
}

}  // namespace svr::bench
