// What people write on a run (a mission or a job) to find it again: a name, tags and notes,
// and whether it is archived (out of the lists, kept whole). Never part of the run's spec:
// editing them changes nothing the run computes.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lakewatch {

struct RunLabels {
  std::string name;               // at most 80 characters; "" = none
  std::vector<std::string> tags;  // at most 16, each 1..32 of letters, digits, - _ . :
  std::string notes;              // at most 4000 characters
  bool archived = false;
};

// An edit: only the labels given change.
struct RunLabelsEdit {
  std::optional<std::string> name;
  std::optional<std::vector<std::string>> tags;
  std::optional<std::string> notes;
  std::optional<bool> archived;
};

// The stored form of tags: ",a,b," (so that one tag matches as LIKE '%,a,%'), and back.
std::string StoredTags(const std::vector<std::string>& tags);
std::vector<std::string> TagsOfStored(const std::string& stored);

}  // namespace lakewatch
