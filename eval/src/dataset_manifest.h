#pragma once

// What the two dataset producers of eval (dataset_builder.cpp from the harness,
// bag_datasets.cpp from a bag) write alike into their manifests. Private to eval.

#include <string>

#include <yaml-cpp/yaml.h>

#include "svr/dataset/dataset_writer.h"
#include "svr/eval/dataset_builder.h"

namespace svr::eval {

/// Counts @p row into @p counts (frames, its command, its scenario).
void CountRow(VariantCounts& counts, const dataset::DatasetRow& row);

/// frames, per_command, per_scenario and content_hash of @p counts as keys of the open map.
void EmitCounts(YAML::Emitter& out, const VariantCounts& counts);

/// Writes @p text to @p path through "<path>.tmp" and a rename: a reader sees all or nothing.
/// @throws std::runtime_error naming the file.
void WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace svr::eval
