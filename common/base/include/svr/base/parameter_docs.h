#pragma once

// Parameter tables generated from the code: a service's whole-file reader (its FromConfig) runs
// on its shipped configuration file with ConfigNode::RecordReads() on, and every parameter it
// read is joined with the service's table of descriptions. The join is exact both ways, so
// the README tables rendered from it cannot drift from the code.

#include <functional>
#include <string>
#include <vector>

#include "svr/base/config.h"

namespace svr {

/// What one configuration key means, for an operator.
struct ParameterDoc {
  std::string key;      ///< as ParameterRead::key: "colocation.solver.rho", "cameras[].rate_hz"
  std::string meaning;  ///< a short sentence, with the unit
};

/// A configuration file a table is rendered from.
struct ParameterFile {
  std::string path;  ///< relative to the source tree: "deploy/config/colocation.yaml"
  /// For a file after the first: when its keys are read, completing "Read only ... (from
  /// <path>):", e.g. "with the sim on a world file". Empty for the first file.
  std::string reaches;
};

/// How to document one service's configuration.
struct ParameterTableSpec {
  std::string service;  ///< as in `svr docs parameters <service>`
  /// The shipped file first; then files that reach keys it leaves unread (keys read only in
  /// another mode, or under an optional section the shipped file leaves out).
  std::vector<ParameterFile> files;
  /// The service's whole-file reader; throws what it throws (svr::ConfigError).
  std::function<void(const ConfigNode& root)> read;
  std::vector<ParameterDoc> docs;
};

/// Markdown for spec.service: per file a line naming it and a table
/// `key | type | default | range | shipped value | meaning` in the order of spec.docs, the
/// first file's with every key its reader read, each later one's with the keys no earlier
/// file reached; then, if any, the optional keys and sections the code looked for that no
/// file has. Files are found under @p source_dir.
/// @throws svr::ConfigError if a file cannot be read or the reader refuses it.
/// @throws std::runtime_error naming the key and the service if a key read has no
///   description, a description names a key no read produced, a key is described twice or
///   with an empty meaning; and if a later file reaches no new key.
std::string RenderParameterTables(const ParameterTableSpec& spec, const std::string& source_dir);

}  // namespace svr
