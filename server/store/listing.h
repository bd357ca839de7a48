// A runs table's query (api/list_query.h) in SQL, for one table: the filters and the text
// search as a WHERE clause of bound values, the order, and the page. Only the names listed
// in ListingColumns reach the SQL text; every value the client sent is a bound parameter.
//
// Pages: in creation order a page token is the last row's seq (a cursor that a new or
// deleted run never shifts); sorted by a column it is the position of the next row.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "api/list_query.h"
#include "api/run_labels.h"
#include "store/database.h"

namespace lakewatch {

struct ListingColumns {
  std::string table;
  std::string select;                           // the columns of a row; the first is seq
  std::map<std::string, std::string> sortable;  // sort name -> SQL expression
  std::map<std::string, std::string> filters;   // filter name -> SQL column (equality)
  std::vector<std::string> searched;            // SQL columns the text is looked for in
};

struct Listing {
  std::vector<SqlRow> rows;  // at most the query's limit
  std::string next_page_token;
  int64_t total = 0;  // rows that pass the filters, on every page
};

// A listing's rows as the typed page the API answers: `to_item` makes each row's record.
template <typename T, typename ToItem>
CountedPage<T> CountedPageOf(const Listing& listing, ToItem&& to_item) {
  CountedPage<T> out;
  for (const SqlRow& r : listing.rows) out.page.items.push_back(to_item(r));
  out.page.next_page_token = listing.next_page_token;
  out.total = listing.total;
  return out;
}

// Writes the labels an edit gives (name, tags, notes, archived: the columns every runs
// table has) to row `id` of `columns.table`, in one transaction.
Status SaveLabels(Database& db, const ListingColumns& columns, const std::string& id,
                  const RunLabelsEdit& edit);

// `query`'s sort and filter names are checked against `columns` by the caller (the edge
// names the unknown one in words); here an unknown one is an invalid argument too, as is a
// page token this listing did not make; the database's own failures are I/O errors.
Result<Listing> QueryListing(Database& db, const ListingColumns& columns, const ListQuery& query);

}  // namespace lakewatch
