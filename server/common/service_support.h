// What the missions and jobs services share: wall-clock time for their records, and
// database failures turned into the API's 500 (a failing store is the server's fault,
// never the client's).
#pragma once

#include <chrono>
#include <vector>

#include "common/api_error.h"
#include "store/database.h"

namespace lakewatch {

// Seconds since the epoch (what the records store as created/started/finished).
inline double WallClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline std::vector<SqlRow> RowsOrInternalError(Result<std::vector<SqlRow>> r) {
  if (!r.ok()) throw ApiError(500, "internal", "database: " + r.message());
  return r.take();
}

inline void DoneOrInternalError(const Result<int64_t>& r) {
  if (!r.ok()) throw ApiError(500, "internal", "database: " + r.message());
}

}  // namespace lakewatch
