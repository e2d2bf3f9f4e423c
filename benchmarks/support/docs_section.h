// docs/benchmarks.md is shared by every benchmark: each owns one "## " section.
#pragma once

#include <string>

namespace svr::bench {

/// Replaces the section of the markdown file @p path whose heading line equals the first line
/// of @p section (a "## ..." heading) up to the next "## " heading, or appends it if absent;
/// creates the file with a short preamble if it does not exist. Written atomically (temporary
/// file + rename), so an interrupted run never leaves a half-written file.
/// @throws std::runtime_error naming the file if it cannot be read or replaced.
void WriteDocsSection(const std::string& path, const std::string& section);

/// Checks before a long run that WriteDocsSection(@p path, ...) will be able to write.
/// @throws std::runtime_error naming the file.
void CheckDocsWritable(const std::string& path);

/// The command that started this program, shell-quoted, as docs/benchmarks.md quotes it.
std::string CommandLine(int argc, char** argv);

}  // namespace svr::bench
