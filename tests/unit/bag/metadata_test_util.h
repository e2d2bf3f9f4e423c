#pragma once

// Helpers for the tests of the `metadata` table: its rows, read with the SQLite C API as ROS 2
// would, and a structural comparison of YAML trees.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace svr::bag::test {

/// (metadata_version, metadata) of every row of @p db3's `metadata` table, oldest first.
inline std::vector<std::pair<int, std::string>> MetadataRows(const std::string& db3) {
  std::vector<std::pair<int, std::string>> rows;
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db3.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << db3;
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, "SELECT metadata_version, metadata FROM metadata ORDER BY id", -1, &s, nullptr),
            SQLITE_OK)
      << db3 << ": " << sqlite3_errmsg(db);
  while (s != nullptr && sqlite3_step(s) == SQLITE_ROW) {
    const auto* text = sqlite3_column_text(s, 1);
    rows.emplace_back(sqlite3_column_int(s, 0), text != nullptr ? reinterpret_cast<const char*>(text) : "");
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return rows;
}

/// "" if @p a and @p b are the same tree (maps compared by key, in any order; sequences in
/// order; scalars as text), else where they first differ.
inline std::string YamlDifference(const YAML::Node& a, const YAML::Node& b, const std::string& at = "") {
  if (a.Type() != b.Type()) return at + ": node types differ";
  switch (a.Type()) {
    case YAML::NodeType::Scalar:
      return a.Scalar() == b.Scalar() ? "" : at + ": '" + a.Scalar() + "' vs '" + b.Scalar() + "'";
    case YAML::NodeType::Sequence: {
      if (a.size() != b.size()) return at + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " items";
      for (std::size_t i = 0; i < a.size(); ++i) {
        const std::string d = YamlDifference(a[i], b[i], at + "[" + std::to_string(i) + "]");
        if (!d.empty()) return d;
      }
      return "";
    }
    case YAML::NodeType::Map: {
      if (a.size() != b.size()) return at + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) + " keys";
      for (const auto& kv : a) {
        const std::string key = kv.first.as<std::string>();
        if (!b[key]) return at + "." + key + ": missing on the right";
        const std::string d = YamlDifference(kv.second, b[key], at + "." + key);
        if (!d.empty()) return d;
      }
      return "";
    }
    default:
      return "";
  }
}

}  // namespace svr::bag::test
