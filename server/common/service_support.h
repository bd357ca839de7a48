// What the missions and jobs services share: wall-clock time for their records, database
// failures as the server's own (an I/O failure, never the client's), retries by
// submission id and list pages.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "api/page.h"
#include "common/identifier.h"
#include "planners/planner_factory.h"
#include "store/database.h"

namespace lakewatch {

// Seconds since the epoch (what the records store as created/started/finished).
inline double WallClockSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A database result, its failure said to be the database's.
template <typename T>
Result<T> FromDatabase(Result<T> r) {
  if (!r.ok()) return r.status().WithContext("database");
  return r;
}
inline Status FromDatabase(const Status& s) { return s.WithContext("database"); }

// The id of the record that `submission_id` made in `table` before, if any: a retry
// answers that record instead of making another.
inline Result<std::optional<std::string>> SubmittedBefore(Database& db, const std::string& table,
                                                          const std::string& submission_id) {
  if (submission_id.empty()) return std::optional<std::string>();
  std::vector<SqlRow> same;
  LW_ASSIGN_OR_RETURN(same,
                      FromDatabase(db.Query("SELECT id FROM " + table + " WHERE submission_id = ?1",
                                            {submission_id})));
  if (same.empty()) return std::optional<std::string>();
  return std::optional<std::string>(same[0].Text(0));
}

// One page of a list: `rows` were read with "seq > AFTER ORDER BY seq LIMIT limit + 1" and
// carry seq in column 0; the next page's token when more rows follow.
template <typename T, typename ToItem>
Page<T> PageOf(const std::vector<SqlRow>& rows, int limit, ToItem&& to_item) {
  Page<T> page;
  for (size_t i = 0; i < rows.size() && static_cast<int>(i) < limit; ++i)
    page.items.push_back(to_item(rows[i]));
  if (static_cast<int>(rows.size()) > limit)
    page.next_page_token = PageToken(rows[limit - 1].Int(0));
  return page;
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
