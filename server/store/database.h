// A small RAII layer over SQLite: one connection, prepared statements with typed
// binds, transactions. Every failure comes back as a Status naming the statement.
// One Database is used from many threads under its own mutex (SQLite's serialized
// mode would do the same; the mutex also keeps multi-statement work atomic).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/status.h"

namespace lakewatch {

using SqlValue = std::variant<std::nullptr_t, int64_t, double, std::string>;

// One result row: columns by position.
struct SqlRow {
  std::vector<SqlValue> values;
  int64_t Int(size_t i) const;
  double Real(size_t i) const;
  std::string Text(size_t i) const;  // "" for NULL
  bool IsNull(size_t i) const { return std::holds_alternative<std::nullptr_t>(values.at(i)); }
};

class Database {
 public:
  // Opens (creating) the file; WAL journal so that readers never wait on a writer.
  static Result<std::unique_ptr<Database>> Open(const std::string& path);
  ~Database();

  // Runs one statement with parameters ?1, ?2, ... and returns its rows.
  Result<std::vector<SqlRow>> Query(const std::string& sql,
                                    const std::vector<SqlValue>& params = {});
  // The same for statements without rows; returns the number of rows changed.
  Result<int64_t> Execute(const std::string& sql, const std::vector<SqlValue>& params = {});
  // Runs `work` inside BEGIN IMMEDIATE ... COMMIT (ROLLBACK if it fails).
  Status Transaction(const std::function<Status(Database&)>& work);
  int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }

 private:
  explicit Database(sqlite3* db) : db_(db) {}
  Result<std::vector<SqlRow>> Run(const std::string& sql, const std::vector<SqlValue>& params,
                                  int64_t* changes);
  sqlite3* db_;
  std::recursive_mutex mutex_;
};

}  // namespace lakewatch
