// svr_bench_dds: one-way latency and throughput of PointCloud2 samples between two processes,
// for our DDS wrapper (svr::dds::Node) against bare Fast DDS with the same transports and QoS.
// Writes the "## DDS transport" section of docs/benchmarks.md with --write-docs.
//
//   svr_bench_dds [--count N] [--rate HZ] [--sizes B,B,...] [--rounds R] [--quick] [--domain D]
//                 [--write-docs [PATH]]
//
// The publisher is this process; for every implementation, size and round it re-executes
// itself as `--role subscriber` (dds_latency_process.h) and talks to it over two pipes:
//   child -> parent (fd 3): "matched" | "error <text>" | "latency <received> <ns>..." |
//                           "burst <index> <received> <span_ns>"
//   parent -> child (stdin): "end latency <sent>" | "end burst <index> <sent>" | "quit"
#include <signal.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "svr/base/cli.h"
#include "dds_latency_process.h"
#include "dds_latency_report.h"
#include "dds_latency_transport.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "svr/dds/domain.h"

namespace svr::bench {
namespace {

constexpr const char* kDefaultDocsPath = "docs/benchmarks.md";
// Requirement: at this rate a reliable stream between two processes loses nothing.
constexpr double kLosslessRateHz = 50.0;
// No match within 10 s is an error; the child gets extra time to start up.
constexpr std::chrono::seconds kMatchTimeout{10};
constexpr std::chrono::seconds kChildStartAllowance{5};
// After "end", the subscriber waits this long past the last sample for stragglers.
constexpr std::int64_t kLatencyIdleNs = 2'000'000'000;
constexpr std::int64_t kBurstIdleNs = 250'000'000;  // keep-last replaces, so some never come
constexpr int kMaxBursts = 255;  // the burst index is one byte of the tag
constexpr std::chrono::seconds kResultTimeout{15};
constexpr std::chrono::seconds kExitTimeout{5};
// Sequence numbers above this are not ours (a stray sample); it bounds the `seen` bitmaps.
constexpr std::uint64_t kMaxSequence = 10'000'000;
// Private domains are picked from the pid in [kFirstDomain, kLastDomain].
constexpr int kFirstDomain = 100;
constexpr int kLastDomain = 230;

struct Options {
  int count = 250;       // paced samples per round and configuration
  double rate_hz = 50;   // paced sample rate
  std::vector<std::size_t> sizes{1024, 100 * 1024, 1024 * 1024};  // serialized bytes
  int rounds = 2;
  // Back-to-back phase: several bursts bounded by time, so that small samples are timed over
  // as long a stretch as large ones (500 samples of 1 KiB take a few ms, too short for a
  // rate), and the median burst survives the ones the shared machine's scheduling spoils.
  int bursts = 4;               // per round and configuration
  int burst_count = 100'000;    // samples per burst, at most
  double burst_seconds = 0.25;  // duration of a burst, at most
  bool quick = false;
  std::optional<int> domain;
  std::string docs_path;  // empty: do not write
  std::string log_level = "warn";
  // --role subscriber
  std::string role;
  std::string impl;
  std::string topic;
};

// ---- subscriber process ---------------------------------------------------------------

/// One back-to-back burst at the subscriber.
struct BurstReception {
  std::vector<bool> seen;
  std::uint64_t received = 0;
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
};

/// What the subscriber callback records; guarded by mutex.
struct Reception {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<bool> seen_latency;
  std::vector<std::int64_t> latencies_ns;
  std::vector<BurstReception> bursts = std::vector<BurstReception>(kMaxBursts + 1);
  std::int64_t last_receive_ns = 0;

  void Record(const sensor_msgs::msg::PointCloud2& cloud, std::int64_t receive_ns) {
    const SampleTag tag = ReadTag(cloud);
    if (tag.sequence > kMaxSequence) return;
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<bool>& seen = tag.phase == Phase::kBurst ? bursts[tag.burst].seen : seen_latency;
    if (seen.size() <= tag.sequence) seen.resize(tag.sequence + 1, false);
    if (seen[tag.sequence]) return;  // a duplicate is not a second delivery
    seen[tag.sequence] = true;
    last_receive_ns = receive_ns;
    if (tag.phase == Phase::kBurst) {
      BurstReception& burst = bursts[tag.burst];
      if (burst.received == 0) burst.first_ns = receive_ns;
      burst.last_ns = receive_ns;
      ++burst.received;
    } else {
      latencies_ns.push_back(receive_ns - tag.send_ns);
    }
    changed.notify_one();
  }

  /// Blocks until @p count samples arrived (latency phase, or burst @p burst) or none
  /// arrived for @p idle_ns.
  void AwaitEnd(Phase phase, std::uint8_t burst, std::uint64_t count, std::int64_t idle_ns) {
    const std::int64_t command_ns = MonotonicNowNs();
    std::unique_lock<std::mutex> lock(mutex);
    while ((phase == Phase::kBurst ? bursts[burst].received : latencies_ns.size()) < count) {
      const std::int64_t deadline = std::max(command_ns, last_receive_ns) + idle_ns;
      const std::int64_t now = MonotonicNowNs();
      if (now >= deadline) break;
      changed.wait_for(lock, std::chrono::nanoseconds(deadline - now));
    }
  }
};

int RunSubscriber(const Options& options, const InterruptCheck& interrupted) {
  const Impl impl = ParseImpl(options.impl);
  const int domain = options.domain.value_or(0);
  Reception reception;
  auto reader = MakeCloudReader(impl, domain, options.topic,
                                [&reception](const sensor_msgs::msg::PointCloud2& cloud, std::int64_t receive_ns) {
                                  reception.Record(cloud, receive_ns);
                                });
  const auto match_deadline = std::chrono::steady_clock::now() + kMatchTimeout;
  while (reader->MatchedWriters() < 1) {
    if (interrupted()) throw Interrupted("interrupted while waiting for the writer");
    if (std::chrono::steady_clock::now() > match_deadline) {
      WriteLineToFd(ChildProcess::kResultFd, "error the " + options.impl + " subscriber matched no writer on " +
                                                 options.topic + " (domain " + std::to_string(domain) +
                                                 ") within " + std::to_string(kMatchTimeout.count()) + " s");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  WriteLineToFd(ChildProcess::kResultFd, "matched");

  LineReader commands(STDIN_FILENO);
  std::string line;
  while (true) {
    const LineReader::Status status = commands.Read(line, std::chrono::hours(1), interrupted);
    if (status == LineReader::Status::kTimeout) continue;
    if (status == LineReader::Status::kEndOfFile) break;
    std::istringstream command(line);
    std::string verb;
    std::string phase;
    command >> verb >> phase;
    if (verb == "quit") return 0;
    if (verb == "end" && phase == "latency") {
      std::uint64_t sent = 0;
      command >> sent;
      reception.AwaitEnd(Phase::kLatency, 0, sent, kLatencyIdleNs);
      std::lock_guard<std::mutex> lock(reception.mutex);
      std::string result = "latency " + std::to_string(reception.latencies_ns.size());
      for (const std::int64_t ns : reception.latencies_ns) result += " " + std::to_string(ns);
      WriteLineToFd(ChildProcess::kResultFd, result);
    } else if (int index = -1; verb == "end" && phase == "burst" && (command >> index) && index >= 0 &&
                               index <= kMaxBursts) {
      std::uint64_t sent = 0;
      command >> sent;
      const auto burst = static_cast<std::uint8_t>(index);
      reception.AwaitEnd(Phase::kBurst, burst, sent, kBurstIdleNs);
      std::lock_guard<std::mutex> lock(reception.mutex);
      const BurstReception& got = reception.bursts[burst];
      WriteLineToFd(ChildProcess::kResultFd, "burst " + std::to_string(index) + " " + std::to_string(got.received) +
                                                 " " + std::to_string(got.last_ns - got.first_ns));
    } else {
      WriteLineToFd(ChildProcess::kResultFd, "error unknown command '" + line + "'");
      return 1;
    }
  }
  std::cerr << "svr_bench_dds subscriber: the parent closed the command pipe\n";
  return 1;
}

// ---- publisher (parent) process -------------------------------------------------------

/// Progress on stderr: a counter updated in place on a terminal, one line per phase otherwise.
class Progress {
 public:
  explicit Progress(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}

  void Count(const char* phase, std::uint64_t done, std::uint64_t total) {
    if (!tty_ || (done % 10 != 0 && done != total)) return;
    std::fprintf(stderr, "\r%s: %s %llu/%llu   ", label_.c_str(), phase, static_cast<unsigned long long>(done),
                 static_cast<unsigned long long>(total));
    std::fflush(stderr);
  }

  void Line(const std::string& text) {
    std::fprintf(stderr, "%s%s: %s\n", tty_ ? "\r" : "", label_.c_str(), text.c_str());
    std::fflush(stderr);
  }

 private:
  std::string label_;
  bool tty_;
};

void SleepUntilNs(std::int64_t wake_ns) {
  timespec wake{};
  wake.tv_sec = static_cast<time_t>(wake_ns / 1'000'000'000LL);
  wake.tv_nsec = static_cast<long>(wake_ns % 1'000'000'000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
  }
}

std::string FormatMs(double ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f ms", ns / 1e6);
  return text;
}

/// One subscriber process, one writer: the paced phase, then the back-to-back phase.
RunResult RunOnce(const Options& options, Impl impl, std::size_t bytes, int round, int domain,
                  const std::string& label, const InterruptCheck& interrupted) {
  const auto check_interrupted = [&interrupted] {
    if (interrupted()) throw Interrupted("interrupted");
  };
  Progress progress(label);
  const std::string topic = "/svr_bench/dds_" + std::string(ImplName(impl)) + "_" + std::to_string(bytes) + "_r" +
                            std::to_string(round);
  RunResult result;
  result.round = round;
  sensor_msgs::msg::PointCloud2 cloud = MakeCloud(bytes);

  // The child first, so it inherits no Fast DDS sockets or segments of this run.
  ChildProcess child({"--role", "subscriber", "--impl", ImplName(impl), "--domain", std::to_string(domain),
                      "--topic", topic, "--log-level", options.log_level},
                     interrupted);
  auto writer = MakeCloudWriter(impl, domain, topic);
  progress.Line("waiting for the subscriber (pid " + std::to_string(child.pid()) + ") to match");
  const std::string matched = child.ReadLine(kMatchTimeout + kChildStartAllowance, "'matched'");
  if (matched.rfind("error ", 0) == 0) throw std::runtime_error(matched.substr(6));
  if (matched != "matched") throw std::runtime_error("unexpected message from the subscriber: " + matched);
  const auto writer_deadline = std::chrono::steady_clock::now() + kMatchTimeout;
  while (writer->MatchedReaders() < 1) {
    check_interrupted();
    if (std::chrono::steady_clock::now() > writer_deadline) {
      throw std::runtime_error("the " + std::string(ImplName(impl)) + " writer on " + topic +
                               " matched no reader within " + std::to_string(kMatchTimeout.count()) +
                               " s although the subscriber matched it");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  // Paced phase: one sample per period on an absolute schedule (a late wake-up does not
  // shift the samples after it).
  const auto period_ns = static_cast<std::int64_t>(1e9 / options.rate_hz);
  const std::int64_t start_ns = MonotonicNowNs() + period_ns;
  for (int i = 0; i < options.count; ++i) {
    SleepUntilNs(start_ns + i * period_ns);
    check_interrupted();
    Tag(cloud, {static_cast<std::uint64_t>(i), Phase::kLatency, 0, MonotonicNowNs()});
    if (!writer->Write(cloud)) ++result.write_failures;
    progress.Count("latency", static_cast<std::uint64_t>(i + 1), static_cast<std::uint64_t>(options.count));
  }
  result.sent = static_cast<std::uint64_t>(options.count);
  child.SendLine("end latency " + std::to_string(result.sent));
  {
    const std::string line = child.ReadLine(kResultTimeout, "the latency result");
    std::istringstream in(line);
    std::string kind;
    std::uint64_t received = 0;
    in >> kind >> received;
    if (kind != "latency") throw std::runtime_error("unexpected message from the subscriber: " + line.substr(0, 200));
    result.latencies_ns.resize(received);
    for (auto& ns : result.latencies_ns) in >> ns;
    if (!in) throw std::runtime_error("malformed latency result from the subscriber: " + line.substr(0, 200));
    result.received = received;
  }
  std::vector<std::int64_t> sorted = result.latencies_ns;
  std::sort(sorted.begin(), sorted.end());
  progress.Line("latency " + std::to_string(result.received) + "/" + std::to_string(result.sent) + " received" +
                (sorted.empty() ? std::string() : ", p50 " + FormatMs(static_cast<double>(sorted[sorted.size() / 2]))));

  // Back-to-back phase: bursts with the subscriber's report (and idle wait) in between.
  const auto burst_limit_ns = static_cast<std::int64_t>(options.burst_seconds * 1e9);
  std::string rates;
  for (int b = 0; b < options.bursts; ++b) {
    check_interrupted();
    BurstResult burst;
    const std::int64_t burst_start_ns = MonotonicNowNs();
    while (burst.sent < static_cast<std::uint64_t>(options.burst_count)) {
      const std::int64_t now = MonotonicNowNs();
      if (now - burst_start_ns > burst_limit_ns) break;
      Tag(cloud, {burst.sent, Phase::kBurst, static_cast<std::uint8_t>(b), now});
      if (!writer->Write(cloud)) ++result.write_failures;
      ++burst.sent;
    }
    burst.write_ns = MonotonicNowNs() - burst_start_ns;
    progress.Count("throughput burst", static_cast<std::uint64_t>(b + 1), static_cast<std::uint64_t>(options.bursts));
    child.SendLine("end burst " + std::to_string(b) + " " + std::to_string(burst.sent));
    const std::string line = child.ReadLine(kResultTimeout, "the throughput result");
    std::istringstream in(line);
    std::string kind;
    int index = -1;
    in >> kind >> index >> burst.received >> burst.span_ns;
    if (kind != "burst" || index != b || !in) {
      throw std::runtime_error("unexpected message from the subscriber: " + line.substr(0, 200));
    }
    char rate[96];
    std::snprintf(rate, sizeof rate, "%s%.0f msg/s (%llu/%llu)", rates.empty() ? "" : ", ", burst.Rate(),
                  static_cast<unsigned long long>(burst.received), static_cast<unsigned long long>(burst.sent));
    rates += rate;
    result.bursts.push_back(burst);
  }
  progress.Line("throughput " + rates);
  if (result.write_failures > 0) progress.Line(std::to_string(result.write_failures) + " writes failed");

  child.SendLine("quit");
  writer.reset();
  child.Wait(kExitTimeout);
  return result;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &utc);
  return text;
}

int Nproc() {  // what `nproc` prints: the CPUs this process may run on
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::thread::hardware_concurrency());
}

int RunPublisher(const Options& options, int argc, char** argv, const InterruptCheck& interrupted) {
  const int pid_domain = kFirstDomain + static_cast<int>(::getpid()) % (kLastDomain - kFirstDomain + 1);
  const int domain = options.domain.value_or(pid_domain);
  for (const std::size_t bytes : options.sizes) MakeCloud(bytes);  // reject impossible sizes before any run
  if (!options.docs_path.empty()) CheckDocsWritable(options.docs_path);
  std::fprintf(stderr,
               "svr_bench_dds: domain %d, sizes", domain);
  for (const std::size_t bytes : options.sizes) std::fprintf(stderr, " %s", SizeLabel(bytes).c_str());
  std::fprintf(stderr, ", %d round(s) of %d samples at %g Hz, then %d bursts of %g s back-to-back\n",
               options.rounds, options.count, options.rate_hz, options.bursts, options.burst_seconds);

  std::vector<ConfigResult> results;
  for (const std::size_t bytes : options.sizes) {
    for (const Impl impl : {Impl::kWrapper, Impl::kBare}) results.push_back({impl, bytes, {}});
  }
  const auto find = [&results](Impl impl, std::size_t bytes) -> ConfigResult& {
    for (auto& result : results) {
      if (result.impl == impl && result.bytes == bytes) return result;
    }
    throw std::logic_error("no slot for a result");
  };
  for (int round = 0; round < options.rounds; ++round) {
    for (std::size_t s = 0; s < options.sizes.size(); ++s) {
      // Alternate which implementation goes first, per size and per round.
      const bool wrapper_first = (static_cast<std::size_t>(round) + s) % 2 == 0;
      for (const Impl impl : wrapper_first ? std::vector<Impl>{Impl::kWrapper, Impl::kBare}
                                           : std::vector<Impl>{Impl::kBare, Impl::kWrapper}) {
        const std::size_t bytes = options.sizes[s];
        const std::string label = "[round " + std::to_string(round + 1) + "/" + std::to_string(options.rounds) + "] " +
                                  SizeLabel(bytes) + " " + ImplName(impl);
        find(impl, bytes).runs.push_back(RunOnce(options, impl, bytes, round, domain, label, interrupted));
      }
    }
  }

  RunInfo info;
  info.command = svr::bench::CommandLine(argc, argv);
  info.date = UtcNow();
  info.nproc = Nproc();
  info.rounds = options.rounds;
  info.count = options.count;
  info.rate_hz = options.rate_hz;
  info.bursts = options.bursts;
  info.burst_count = options.burst_count;
  info.burst_seconds = options.burst_seconds;
  info.domain = domain;

  std::cout << "DDS transport, " << info.date << ", nproc " << info.nproc << ": " << info.command << "\n\n"
            << ResultTable(results, options.sizes) << "\n"
            << TargetVerdict(results, options.sizes) << "\n"
            << RoundTable(results, options.sizes);
  std::cout.flush();
  if (!options.docs_path.empty()) {
    WriteDocsSection(options.docs_path, DocsSection(results, options.sizes, info));
    std::fprintf(stderr, "svr_bench_dds: wrote the DDS transport section of %s\n", options.docs_path.c_str());
  }

  // Requirement: a reliable stream at 50 Hz between two processes loses nothing.
  int status = 0;
  for (const auto& result : results) {
    const std::uint64_t lost = result.Sent() - result.Received();
    if (lost == 0) continue;
    const bool required = options.rate_hz <= kLosslessRateHz;
    std::fprintf(stderr, "svr_bench_dds: %s: %s lost %llu of %llu paced samples at %g Hz on a reliable QoS%s\n",
                 required ? "FAILED" : "warning", (SizeLabel(result.bytes) + " " + ImplName(result.impl)).c_str(),
                 static_cast<unsigned long long>(lost), static_cast<unsigned long long>(result.Sent()),
                 options.rate_hz, required ? " (required: no loss at 50 Hz)" : "");
    if (required) status = 1;
  }
  return status;
}

/// The profiles files would replace the transports and QoS being compared; ignore them.
void IgnoreXmlProfiles() {
  if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file != nullptr && *file != '\0') {
    std::fprintf(stderr, "svr_bench_dds: ignoring FASTRTPS_DEFAULT_PROFILES_FILE=%s (the benchmark fixes its QoS)\n",
                 file);
  }
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);
}

}  // namespace
}  // namespace svr::bench

int main(int argc, char** argv) {
  // First, before any thread: SIGINT/SIGTERM become a flag, so that an interrupted run still
  // stops its subscriber and deletes its DDS entities (and shared-memory segments).
  svr::ShutdownSignal shutdown;
  const svr::bench::InterruptCheck interrupted = [&shutdown] { return shutdown.Requested(); };
  using svr::bench::Options;
  constexpr int kMaxBurstsOption = svr::bench::kMaxBursts + 1;
  Options options;
  CLI::App app{"svr_bench_dds: PointCloud2 latency and throughput between two processes, our DDS wrapper "
               "against bare Fast DDS"};
  app.add_option("--count", options.count, "paced samples per round and configuration (default 250)")
      ->check(CLI::Range(1, 1'000'000));
  app.add_option("--rate", options.rate_hz, "paced sample rate in Hz (default 50)")->check(CLI::Range(0.1, 10000.0));
  app.add_option("--sizes", options.sizes, "serialized sample sizes in bytes (default 1024,102400,1048576)")
      ->delimiter(',')
      ->check(CLI::Range(std::size_t{256}, std::size_t{4 * 1024 * 1024 - 4096}));
  app.add_option("--rounds", options.rounds, "rounds, implementations alternating (default 2)")
      ->check(CLI::Range(1, 100));
  app.add_option("--bursts", options.bursts, "back-to-back bursts per round and configuration (default 4)")
      ->check(CLI::Range(1, kMaxBurstsOption));
  app.add_option("--burst-count", options.burst_count, "samples per burst, at most (default 100000)")
      ->check(CLI::Range(2, 1'000'000));
  app.add_option("--burst-seconds", options.burst_seconds, "duration of a burst in s, at most (default 0.25)")
      ->check(CLI::Range(0.01, 60.0));
  app.add_flag("--quick", options.quick, "smoke run: 50 paced samples, 1 round, 2 bursts of 0.2 s (< 20 s)");
  app.add_option("--domain", options.domain, "DDS domain (default: from the pid, in [100, 230])")
      ->check(CLI::Range(0, svr::dds::kMaxDomainId));
  CLI::Option* docs = app.add_option("--write-docs", options.docs_path,
                                     "replace the DDS transport section of this markdown file (default "
                                     "docs/benchmarks.md if given without a value)")
                          ->expected(0, 1);
  app.add_option("--log-level", options.log_level, "trace, debug, info, warn (default), error, critical, off");
  app.add_option("--role", options.role, "internal: 'subscriber' for the re-executed child")->group("");
  app.add_option("--impl", options.impl, "internal: wrapper or bare")->group("");
  app.add_option("--topic", options.topic, "internal: the benchmark topic")->group("");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;

  try {
    svr::bench::IgnoreXmlProfiles();
    svr::InitLogging("svr_bench_dds", options.log_level);
    svr::bench::RouteFastDdsLogToStderr();
    if (options.role == "subscriber") return svr::bench::RunSubscriber(options, interrupted);
    if (!options.role.empty()) throw std::invalid_argument("unknown --role '" + options.role + "'");

    if (docs->count() > 0 && options.docs_path.empty()) options.docs_path = svr::bench::kDefaultDocsPath;
    if (options.quick) {
      if (app.count("--count") == 0) options.count = 50;
      if (app.count("--rounds") == 0) options.rounds = 1;
      if (app.count("--bursts") == 0) options.bursts = 2;
      if (app.count("--burst-seconds") == 0) options.burst_seconds = 0.2;
    }
    ::signal(SIGPIPE, SIG_IGN);  // a dead child shows as EPIPE with its exit status, not as our death
    return svr::bench::RunPublisher(options, argc, argv, interrupted);
  } catch (const svr::bench::Interrupted& error) {
    std::cerr << "svr_bench_dds" << (options.role.empty() ? "" : " " + options.role) << ": " << error.what()
              << " by signal " << shutdown.SignalNumber() << "\n";
    return 130;
  } catch (const std::exception& error) {
    std::cerr << "svr_bench_dds" << (options.role.empty() ? "" : " " + options.role) << ": " << error.what() << "\n";
    return 1;
  }
}
