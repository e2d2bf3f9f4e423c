// `svr bag info`, `reindex`, `filter`, `play` and `export`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "svr/bag/bag_player.h"

namespace svr {
class ShutdownSignal;
}

namespace svr::cli {

/// Prints duration, topics, types, counts, rates and size of a bag folder or .db3 file.
int BagInfo(const std::string& path);

/// Rebuilds metadata.yaml of a bag folder from its .db3 files (e.g. after a crash).
int BagReindex(const std::string& path);

struct BagPlayCommand {
  std::string path;
  double rate = 1.0;
  double start_offset_s = 0;
  bool loop = false;
  std::vector<std::string> topics;
  std::vector<std::string> remaps;  ///< "from:=to"
  bool clock = false;               ///< publish /clock with the bag's time
  double wait_for_subscribers_s = 0;  ///< wait until every topic has a reader (at most this long)
  /// > 0: the player's threads run SCHED_FIFO at this priority where the process may (root,
  /// CAP_SYS_NICE or RLIMIT_RTPRIO), else the normal scheduler with a notice; 0: the normal
  /// scheduler. On by default: without it the play timing target is missed on a busy machine
  /// (docs/benchmarks.md, "Recorder").
  int realtime_priority = bag::PlayOptions::kDefaultRealtimePriority;
};

/// Copies a time range and/or some topics of a bag into a new bag. Returns the exit code.
int BagFilter(const std::string& input, const std::string& output, std::optional<double> start_s,
              std::optional<double> end_s, const std::vector<std::string>& topics);

/// Republishes a bag's messages with their recorded timing. Returns the exit code.
int BagPlay(const BagPlayCommand& command, ShutdownSignal& shutdown);

struct BagExportCommand {
  std::string bag;
  std::string output;
  std::string image_topic;  ///< "" = the AR image if the bag has it, else the real camera
  std::string size;         ///< "WxH" (e.g. "200x88" as CIL), "" = as recorded
  double max_age_s = 0.2;
  std::optional<double> start_s;
  std::optional<double> end_s;
};

/// Writes a CIL training dataset (PNG + index.csv + dataset.yaml) from a bag; progress on
/// stderr, a summary with the skip reasons on stdout.
/// @return 0 when frames were written; 1 when none was (every frame skipped: the summary says
///         why); 2 for bad arguments, a missing bag or an output folder that holds files.
int BagExport(const BagExportCommand& command);

}  // namespace svr::cli
