// One page of a list resource: its items and, when more follow, the token of the next page.
#pragma once

#include <string>
#include <vector>

namespace lakewatch {

template <typename T>
struct Page {
  std::vector<T> items;
  std::string next_page_token;  // empty on the last page
};

}  // namespace lakewatch
