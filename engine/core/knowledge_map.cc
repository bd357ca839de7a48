#include "core/knowledge_map.h"

#include <algorithm>
#include <array>
#include <functional>

namespace lakewatch {

void KnowledgeMap::Record(const Cell& cell, double k_agent) {
  if (!map_->InBounds(cell)) return;
  double& k = k_[map_->index(cell)];
  k = std::max(k, k_agent);
}

double KnowledgeMap::Local(const Cell& x) const {
  const double own = at(x);
  if (own != 0.0) return own;
  std::array<double, 9> v{};
  int n = 0;
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) v[n++] = at({x.row + dr, x.col + dc});
  std::partial_sort(v.begin(), v.begin() + 3, v.end(), std::greater<double>());
  return (v[0] + v[1] + v[2]) / 3.0;
}

}  // namespace lakewatch
