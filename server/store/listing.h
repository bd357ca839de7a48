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

// `query`'s sort and filter names are checked against `columns` by the caller (the edge
// names the unknown one in words); here an unknown one is an invalid argument too, as is a
// page token this listing did not make; the database's own failures are I/O errors.
Result<Listing> QueryListing(Database& db, const ListingColumns& columns, const ListQuery& query);

}  // namespace lakewatch
