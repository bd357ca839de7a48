// The knowledge map K (paper §IV-C, channel B; docs/implementation-notes.md §5): 0 where no agent
// has sampled, else the best k_agent of the agents that sampled there.
#pragma once

#include <vector>

#include "core/cell.h"
#include "core/grid_map.h"

namespace lakewatch {

class KnowledgeMap {
 public:
  explicit KnowledgeMap(const GridMap& map) : map_(&map), k_(map.size(), 0.0) {}

  void Clear() { std::fill(k_.begin(), k_.end(), 0.0); }
  // K(cell) = max(K(cell), k_agent).
  void Record(const Cell& cell, double k_agent);
  double at(const Cell& cell) const { return map_->InBounds(cell) ? k_[map_->index(cell)] : 0.0; }
  const std::vector<double>& values() const { return k_; }

  // k_local of Eq. 13: K(x) when x was visited, else the mean of the 3 largest of
  // the 9 values of the 3x3 neighbourhood of x (centre included; cells off the grid
  // count as 0).
  double Local(const Cell& x) const;

 private:
  const GridMap* map_;
  std::vector<double> k_;
};

}  // namespace lakewatch
