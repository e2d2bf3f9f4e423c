// `svr bag info` and `svr bag reindex`.
#pragma once

#include <string>

namespace svr::cli {

/// Prints duration, topics, types, counts, rates and size of a bag folder or .db3 file.
int BagInfo(const std::string& path);

/// Rebuilds metadata.yaml of a bag folder from its .db3 files (e.g. after a crash).
int BagReindex(const std::string& path);

}  // namespace svr::cli
