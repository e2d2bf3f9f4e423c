#pragma once

// Private helpers of svr_bag: RAII wrappers over the SQLite C API that throw
// std::runtime_error naming the database path and sqlite3_errmsg(), plus the bag folder's
// file listing. Not installed, not part of the public API.

#include <sqlite3.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace svr::bag::detail {

class Db {
 public:
  /// @p flags: SQLITE_OPEN_READONLY, or SQLITE_OPEN_READWRITE [| SQLITE_OPEN_CREATE].
  Db(std::string path, int flags) : path_(std::move(path)) {
    const int rc = sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      db_ = nullptr;
      throw std::runtime_error("cannot open SQLite database '" + path_ + "': " + msg);
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, 2000);
  }
  ~Db() { sqlite3_close(db_); }  // all statements are finalized first (Stmt lifetimes)
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  sqlite3* get() const { return db_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(what + " in '" + path_ + "': " + sqlite3_errmsg(db_));
  }
  void Exec(const std::string& sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err != nullptr ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw std::runtime_error("SQL '" + sql + "' failed in '" + path_ + "': " + msg);
    }
  }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(const Db& db, const std::string& sql) : db_(&db) {
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      db.Fail("cannot prepare '" + sql + "'");
    }
  }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  /// @return true if a row is available, false when done.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    db_->Fail(std::string("cannot execute '") + sqlite3_sql(stmt_) + "'");
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  void BindInt64(int i, std::int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); }
  void BindText(int i, const std::string& v) {
    Check(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_STATIC, SQLITE_UTF8));
  }
  /// The bytes must stay alive until Reset().
  void BindBlob(int i, const std::vector<std::uint8_t>& v) {
    // A zero-length blob bound from an empty vector's nullptr would become NULL.
    Check(v.empty() ? sqlite3_bind_zeroblob(stmt_, i, 0)
                    : sqlite3_bind_blob64(stmt_, i, v.data(), v.size(), SQLITE_STATIC));
  }
  std::int64_t Int64(int col) const { return sqlite3_column_int64(stmt_, col); }
  bool IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  std::string Text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p != nullptr ? std::string(reinterpret_cast<const char*>(p),
                                      static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
                        : std::string();
  }
  std::vector<std::uint8_t> Blob(int col) const {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, col));
    const auto n = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
    return p != nullptr ? std::vector<std::uint8_t>(p, p + n) : std::vector<std::uint8_t>();
  }

 private:
  void Check(int rc) const {
    if (rc != SQLITE_OK) db_->Fail(std::string("cannot bind a parameter of '") + sqlite3_sql(stmt_) + "'");
  }
  const Db* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// "<stem>_<n>.db3" -> n; -1 if the name carries no number.
inline long long SplitNumber(const std::filesystem::path& p) {
  const std::string stem = p.stem().string();
  const auto us = stem.find_last_of('_');
  const std::string digits = us == std::string::npos ? std::string() : stem.substr(us + 1);
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return -1;
  }
  return std::strtoll(digits.c_str(), nullptr, 10);
}

/// Every regular "*.db3" file of @p dir, sorted by the split number in its name (then name).
inline std::vector<std::filesystem::path> ListDbFiles(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".db3") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
    const auto na = SplitNumber(a);
    const auto nb = SplitNumber(b);
    return na != nb ? na < nb : a.filename() < b.filename();
  });
  return files;
}

}  // namespace svr::bag::detail
