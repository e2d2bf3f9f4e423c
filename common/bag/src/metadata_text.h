#pragma once

// Private to svr_bag: the rosbag2 metadata as text, for metadata.yaml and for the
// `metadata` table of each .db3 file. Not installed, not part of the public API.

#include <string>

#include "sqlite_util.h"
#include "svr/bag/bag_reader.h"

namespace svr::bag::detail {

/// rosbag2 metadata version of everything written here. 5 is the newest layout both Humble
/// (reads <= 5) and Jazzy read: it adds `files` to version 4; `custom_data` (6),
/// `type_description_hash` (7) and `ros_distro` (8) are later.
constexpr int kMetadataVersion = 5;

/// The rosbag2 sqlite3 schema version our files carry in their `schema` table (Humble's,
/// rosbag2 >= 0.15.4; Jazzy writes 4). Only files of this version get metadata rows from
/// Reindex: rosbag2 parses a file's QoS text by the version of its newest row, and a row of
/// version 5 in a file whose QoS text follows version 9 (strings for the enums) would make it
/// parse that text wrongly.
constexpr int kSchemaVersion = 3;

/// @p info as rosbag2's BagMetadata YAML map (version, storage_identifier, ..., files): the
/// value of metadata.yaml's `rosbag2_bagfile_information` key, and what rosbag2 stores in the
/// `metadata` table (`YAML::Dump` of the encoded BagMetadata, without that key).
/// @throws std::runtime_error if the YAML emitter fails.
std::string BagMetadataYaml(const BagInfo& info);

/// Appends the row (kMetadataVersion, BagMetadataYaml(@p info)) to the `metadata` table of
/// @p db, as rosbag2_storage_sqlite3's update_metadata() does (the newest row, the largest id,
/// is the current one). The caller owns the transaction.
/// @throws std::runtime_error naming the file and sqlite3_errmsg().
void InsertMetadataRow(const Db& db, const BagInfo& info);

}  // namespace svr::bag::detail
