// What the missions and jobs services share: wall-clock time for their records, and
// database failures turned into the API's 500 (a failing store is the server's fault,
// never the client's).
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/api_error.h"
#include "common/identifier.h"
#include "planners/planner_factory.h"
#include "store/database.h"

namespace lakewatch {

// Seconds since the epoch (what the records store as created/started/finished).
inline double WallClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

inline std::vector<SqlRow> RowsOrInternalError(Result<std::vector<SqlRow>> r) {
  if (!r.ok()) throw ApiError(500, "internal", "database: " + r.message());
  return r.take();
}

inline void DoneOrInternalError(const Result<int64_t>& r) {
  if (!r.ok()) throw ApiError(500, "internal", "database: " + r.message());
}

// The id of the record that `submission_id` made in `table` before, if any: a retry
// answers that record instead of making another.
inline std::optional<std::string> SubmittedBefore(Database& db, const std::string& table,
                                                  const std::string& submission_id) {
  if (submission_id.empty()) return std::nullopt;
  const std::vector<SqlRow> same = RowsOrInternalError(
      db.Query("SELECT id FROM " + table + " WHERE submission_id = ?1", {submission_id}));
  if (same.empty()) return std::nullopt;
  return same[0].Text(0);
}

// One page of a list: `rows` were read with "seq > AFTER ORDER BY seq LIMIT limit + 1" and
// carry seq in column 0; {"items": [...]} and, when more rows follow, "next_page_token".
template <typename ToItem>
nlohmann::json PageOf(const std::vector<SqlRow>& rows, int limit, ToItem&& to_item) {
  nlohmann::json items = nlohmann::json::array();
  for (size_t i = 0; i < rows.size() && static_cast<int>(i) < limit; ++i)
    items.push_back(to_item(rows[i]));
  nlohmann::json out = {{"items", items}};
  if (static_cast<int>(rows.size()) > limit)
    out["next_page_token"] = PageToken(rows[limit - 1].Int(0));
  return out;
}

// Why `planner` cannot be named by a mission or an evaluation ("" when it can): the
// heuristics of PlannerNames() and ddqn.
inline std::string UnknownPlanner(const std::string& planner) {
  std::vector<std::string> known = PlannerNames();
  known.push_back("ddqn");
  std::string all;
  for (const std::string& k : known) {
    if (k == planner) return "";
    all += (all.empty() ? "" : ", ") + k;
  }
  return "\"" + planner + "\" is not one of " + all;
}

}  // namespace lakewatch
