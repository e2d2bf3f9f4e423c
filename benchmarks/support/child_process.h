// Benchmarks run the product's executables as child processes, as a user would.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace svr::bench {

/// Starts @p args (argv[0] an executable path) with stdout and stderr written to @p log.
/// Returns the child's pid (the child exits 127 if it cannot be executed).
pid_t SpawnLogged(const std::vector<std::string>& args, const std::string& log);

/// SIGTERM, then waits; returns the exit code, -1 if the child died of a signal.
int StopChild(pid_t pid);

}  // namespace svr::bench
