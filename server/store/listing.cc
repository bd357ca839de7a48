#include "store/listing.h"

#include "common/identifier.h"

namespace lakewatch {

namespace {

// LIKE's wildcards in the user's text match themselves.
std::string LikePattern(const std::string& text) {
  std::string out = "%";
  for (char c : text) {
    if (c == '%' || c == '_' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "%";
}

// A failure of the database itself (not of the query's arguments), named as such.
Result<std::vector<SqlRow>> Stored(Result<std::vector<SqlRow>> rows) {
  if (!rows.ok()) return rows.status().WithContext("database");
  return rows;
}

Result<int64_t> ParseOffsetToken(const std::string& token) {
  if (token.empty()) return int64_t{0};
  const bool digits = token.size() >= 2 && token.size() <= 12 && token[0] == 'o' &&
                      token.find_first_not_of("0123456789", 1) == std::string::npos;
  if (!digits) return Status::InvalidArgument("page_token: not a token of this sorted list");
  return static_cast<int64_t>(std::stoll(token.substr(1)));
}

}  // namespace

Result<Listing> QueryListing(Database& db, const ListingColumns& columns, const ListQuery& query) {
  std::string where = "1";
  std::vector<SqlValue> params;
  auto bind = [&params](SqlValue v) {
    params.push_back(std::move(v));
    return "?" + std::to_string(params.size());
  };
  for (const auto& [name, value] : query.equals) {
    auto column = columns.filters.find(name);
    if (column == columns.filters.end())
      return Status::InvalidArgument(name + ": not a filter of " + columns.table);
    where += " AND " + column->second + " = " + bind(value);
  }
  if (!query.tag.empty()) where += " AND tags LIKE " + bind(LikePattern("," + query.tag + ","));
  if (query.archived == ArchivedFilter::kHidden) where += " AND archived = 0";
  if (query.archived == ArchivedFilter::kOnly) where += " AND archived = 1";
  if (query.created_after) where += " AND created >= " + bind(*query.created_after);
  if (query.created_before) where += " AND created < " + bind(*query.created_before);
  if (!query.text.empty()) {
    const std::string pattern = bind(LikePattern(query.text));
    std::string any;
    for (const std::string& c : columns.searched)
      any += (any.empty() ? "" : " OR ") + c + " LIKE " + pattern + " ESCAPE '\\'";
    where += " AND (" + any + ")";
  }

  Listing out;
  std::vector<SqlRow> counted;
  LW_ASSIGN_OR_RETURN(
      counted,
      Stored(db.Query("SELECT COUNT(*) FROM " + columns.table + " WHERE " + where, params)));
  out.total = counted[0].Int(0);

  const bool sorted = !query.sort.empty();
  std::string order;
  int64_t offset = 0;
  if (sorted) {
    auto expr = columns.sortable.find(query.sort);
    if (expr == columns.sortable.end())
      return Status::InvalidArgument("sort: " + query.sort + " is not a column of " +
                                     columns.table);
    LW_ASSIGN_OR_RETURN(offset, ParseOffsetToken(query.page_token));
    const char* dir = query.descending ? " DESC" : " ASC";
    // Rows without the value (a field mission's RMSE) last, either way; ties by creation.
    order = " ORDER BY (" + expr->second + ") IS NULL, " + expr->second + dir + ", seq" + dir;
  } else {
    int64_t from = 0;  // the last row of the page before (0: none)
    LW_ASSIGN_OR_RETURN(from, ParsePageToken(query.page_token));
    const bool newest = query.order == ListOrder::kNewestFirst;
    if (from > 0) where += newest ? " AND seq < " + bind(from) : " AND seq > " + bind(from);
    order = newest ? " ORDER BY seq DESC" : " ORDER BY seq";
  }
  const std::string sql = "SELECT " + columns.select + " FROM " + columns.table + " WHERE " +
                          where + order + " LIMIT " + bind(int64_t{query.limit} + 1) + " OFFSET " +
                          bind(offset);
  LW_ASSIGN_OR_RETURN(out.rows, Stored(db.Query(sql, params)));
  if (static_cast<int>(out.rows.size()) > query.limit) {
    out.rows.resize(query.limit);
    out.next_page_token =
        sorted ? "o" + std::to_string(offset + query.limit) : PageToken(out.rows.back().Int(0));
  }
  return out;
}

Status SaveLabels(Database& db, const ListingColumns& columns, const std::string& id,
                  const RunLabelsEdit& edit) {
  return db.Transaction([&](Database& d) -> Status {
    auto set = [&](const char* column, SqlValue value) -> Status {
      return d
          .Execute("UPDATE " + columns.table + " SET " + column + " = ?2 WHERE id = ?1",
                   {id, std::move(value)})
          .status();
    };
    if (edit.name) LW_RETURN_IF_ERROR(set("name", *edit.name));
    if (edit.tags) LW_RETURN_IF_ERROR(set("tags", StoredTags(*edit.tags)));
    if (edit.notes) LW_RETURN_IF_ERROR(set("notes", *edit.notes));
    if (edit.archived) LW_RETURN_IF_ERROR(set("archived", int64_t{*edit.archived}));
    return Status::Ok();
  });
}

}  // namespace lakewatch
