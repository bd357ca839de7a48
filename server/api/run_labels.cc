#include "api/run_labels.h"

namespace lakewatch {

std::string StoredTags(const std::vector<std::string>& tags) {
  if (tags.empty()) return "";
  std::string out = ",";
  for (const std::string& t : tags) out += t + ",";
  return out;
}

std::vector<std::string> TagsOfStored(const std::string& stored) {
  std::vector<std::string> out;
  size_t from = 0;
  while (from < stored.size()) {
    size_t comma = stored.find(',', from);
    if (comma == std::string::npos) comma = stored.size();
    if (comma > from) out.push_back(stored.substr(from, comma - from));
    from = comma + 1;
  }
  return out;
}

}  // namespace lakewatch
