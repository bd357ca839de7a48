#include "store/database.h"

#include <cstdio>

namespace lakewatch {

int64_t SqlRow::Int(size_t i) const {
  const SqlValue& v = values.at(i);
  if (const int64_t* p = std::get_if<int64_t>(&v)) return *p;
  if (const double* d = std::get_if<double>(&v)) return static_cast<int64_t>(*d);
  return 0;
}

double SqlRow::Real(size_t i) const {
  const SqlValue& v = values.at(i);
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const int64_t* p = std::get_if<int64_t>(&v)) return static_cast<double>(*p);
  return 0.0;
}

std::string SqlRow::Text(size_t i) const {
  const SqlValue& v = values.at(i);
  if (const std::string* s = std::get_if<std::string>(&v)) return *s;
  if (const int64_t* p = std::get_if<int64_t>(&v)) return std::to_string(*p);
  return "";
}

// A failed statement by what failed: a constraint is a conflict with what is stored, a busy
// or locked database may serve on a retry, a statement that does not compile is a bug, a
// full disk is I/O with the reason "insufficient_storage" (HTTP 507), and the rest (a
// failing disk, a damaged file, a read-only folder) I/O with "storage_failed" (HTTP 503).
namespace {

Status SqlFailure(int rc, const char* message, const std::string& sql) {
  const std::string what = "sql: " + std::string(message) + " in: " + sql;
  switch (rc & 0xff) {
    case SQLITE_CONSTRAINT:
      return Status::Conflict(what);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Status::Unavailable(what);
    case SQLITE_ERROR:
    case SQLITE_MISUSE:
    case SQLITE_RANGE:
      return Status::Internal(what);
    // What the disk did, in words for the client; the statement goes to the log only.
    case SQLITE_FULL:
      std::fprintf(stderr, "lakewatch: %s\n", what.c_str());
      return Status::IoError("the disk is full (" + std::string(message) +
                             "): nothing was recorded")
          .WithReason("insufficient_storage");
    default:
      std::fprintf(stderr, "lakewatch: %s\n", what.c_str());
      return Status::IoError(std::string(message) +
                             ": the data folder cannot be read or written (is it writable, is its "
                             "disk sound?)")
          .WithReason("storage_failed");
  }
}

}  // namespace

Result<std::unique_ptr<Database>> Database::Open(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(
      path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    sqlite3_close(db);
    return Status::IoError(path + ": cannot open the database: " + message);
  }
  std::unique_ptr<Database> out(new Database(db));
  sqlite3_busy_timeout(db, 5000);
  // The server is the database's only user: with the exclusive lock taken before WAL, SQLite
  // keeps the WAL index in its own memory instead of memory-mapping a -shm file, which would
  // kill the process with SIGBUS when the folder's disk fails or becomes read-only.
  for (const char* pragma :
       {"PRAGMA locking_mode=EXCLUSIVE", "PRAGMA journal_mode=WAL", "PRAGMA synchronous=NORMAL",
        "PRAGMA foreign_keys=ON", "PRAGMA mmap_size=0"}) {
    Result<std::vector<SqlRow>> r = out->Query(pragma);
    if (!r.ok()) return r.status().WithContext(path);
  }
  return out;
}

Database::~Database() { sqlite3_close(db_); }

Result<std::vector<SqlRow>> Database::Query(const std::string& sql,
                                            const std::vector<SqlValue>& params) {
  return Run(sql, params, nullptr);
}

Result<int64_t> Database::Execute(const std::string& sql, const std::vector<SqlValue>& params) {
  int64_t changes = 0;
  Result<std::vector<SqlRow>> r = Run(sql, params, &changes);
  if (!r.ok()) return r.status();
  return changes;
}

Result<std::vector<SqlRow>> Database::Run(const std::string& sql,
                                          const std::vector<SqlValue>& params, int64_t* changes) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  sqlite3_stmt* stmt = nullptr;
  if (const int rc = sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr); rc != SQLITE_OK)
    return SqlFailure(rc, sqlite3_errmsg(db_), sql);
  struct Finalize {
    sqlite3_stmt* s;
    ~Finalize() { sqlite3_finalize(s); }
  } finalize{stmt};
  for (size_t i = 0; i < params.size(); ++i) {
    const int k = static_cast<int>(i + 1);
    const SqlValue& v = params[i];
    int rc = SQLITE_OK;
    if (std::holds_alternative<std::nullptr_t>(v)) rc = sqlite3_bind_null(stmt, k);
    if (const int64_t* p = std::get_if<int64_t>(&v)) rc = sqlite3_bind_int64(stmt, k, *p);
    if (const double* d = std::get_if<double>(&v)) rc = sqlite3_bind_double(stmt, k, *d);
    if (const std::string* s = std::get_if<std::string>(&v))
      rc = sqlite3_bind_text(stmt, k, s->data(), static_cast<int>(s->size()), SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) return Status::Internal("sql: cannot bind ?" + std::to_string(k));
  }
  std::vector<SqlRow> rows;
  while (true) {
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) return SqlFailure(rc, sqlite3_errmsg(db_), sql);
    SqlRow row;
    const int n = sqlite3_column_count(stmt);
    for (int c = 0; c < n; ++c) {
      switch (sqlite3_column_type(stmt, c)) {
        case SQLITE_INTEGER:
          row.values.emplace_back(static_cast<int64_t>(sqlite3_column_int64(stmt, c)));
          break;
        case SQLITE_FLOAT:
          row.values.emplace_back(sqlite3_column_double(stmt, c));
          break;
        case SQLITE_NULL:
          row.values.emplace_back(nullptr);
          break;
        default: {
          const char* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
          row.values.emplace_back(
              std::string(text ? text : "", static_cast<size_t>(sqlite3_column_bytes(stmt, c))));
        }
      }
    }
    rows.push_back(std::move(row));
  }
  if (changes) *changes = sqlite3_changes(db_);
  return rows;
}

Status Database::Transaction(const std::function<Status(Database&)>& work) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  Result<int64_t> begin = Execute("BEGIN IMMEDIATE");
  if (!begin.ok()) return begin.status();
  Status st = work(*this);
  Result<int64_t> end = Execute(st.ok() ? "COMMIT" : "ROLLBACK");
  if (st.ok() && !end.ok()) return end.status();
  return st;
}

}  // namespace lakewatch
