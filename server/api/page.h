// One page of a list resource: its items and, when more follow, the token of the next page.
#pragma once

#include <string>
#include <vector>

namespace lakewatch {

// Which end of a list its first page is: the oldest records, or the newest (what a runs
// table shows first). A page token continues in the same order.
enum class ListOrder { kOldestFirst, kNewestFirst };

template <typename T>
struct Page {
  std::vector<T> items;
  std::string next_page_token;  // empty on the last page
};

}  // namespace lakewatch
