// What a runs table asks of a list resource (missions, jobs): one page, in an order, of
// the records that pass its filters and text search. Typed here; read from the query
// string at the edge (http/list_params.cc) and turned into SQL by store/listing.h.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "api/page.h"

namespace lakewatch {

// Archived records are out of the way, not gone: hidden unless asked for.
enum class ArchivedFilter { kHidden, kOnly, kAll };

struct ListQuery {
  int limit = 20;
  std::string page_token;
  ListOrder order = ListOrder::kOldestFirst;  // by creation, when `sort` is empty
  std::string sort;                           // a column the resource sorts by; "" = creation
  bool descending = false;                    // the direction of `sort`
  std::string text;                           // found in the id, name, notes, tags, ...
  std::map<std::string, std::string> equals;  // filter name -> value (map=ypacarai, ...)
  std::string tag;                            // one of the record's tags
  ArchivedFilter archived = ArchivedFilter::kHidden;
  std::optional<double> created_after, created_before;  // seconds since the epoch
};

// A page of a list and how many records pass the query's filters in all.
template <typename T>
struct CountedPage {
  Page<T> page;
  int64_t total = 0;
};

}  // namespace lakewatch
