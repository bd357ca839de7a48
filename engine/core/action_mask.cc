#include "core/action_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace lakewatch {

namespace {
// numpy's max: NaN if any entry is NaN.
double NumpyMax(const QValues& q) {
  double m = -std::numeric_limits<double>::infinity();
  for (double v : q) {
    if (std::isnan(v)) return v;
    m = std::max(m, v);
  }
  return m;
}
}  // namespace

ActionSet SafeActions(const GridMap& map, const Cell& from, int movement_length) {
  ActionSet safe{};
  for (int a = 0; a < kActionCount; ++a)
    safe[a] = map.IsWater(ActionDestination(from, a, movement_length));
  return safe;
}

int ArgMax(const QValues& q) {
  int best = 0;
  for (int a = 0; a < kActionCount; ++a) {
    if (std::isnan(q[a])) return a;
    if (q[a] > q[best]) best = a;
  }
  return best;
}

void ApplyRevisitMask(std::vector<QValues>& q, const std::vector<Cell>& positions,
                      const std::vector<std::vector<Cell>>& recent, int movement_length) {
  for (size_t i = 0; i < q.size() && i < recent.size(); ++i)
    for (int a = 0; a < kActionCount; ++a) {
      const Cell to = ActionDestination(positions[i], a, movement_length);
      for (const Cell& c : recent[i])
        if (c == to) q[i][a] = kRevisitQ;
    }
}

void ApplyNoGoBack(std::vector<QValues>& q, const std::vector<int>& previous_actions) {
  for (size_t i = 0; i < q.size() && i < previous_actions.size(); ++i)
    if (previous_actions[i] >= 0) q[i][ReverseAction(previous_actions[i])] = kNoGoBackQ;
}

std::vector<int> ConsensusActions(const GridMap& map, const std::vector<Cell>& positions,
                                  const std::vector<bool>& active, std::vector<QValues>& q,
                                  int movement_length) {
  const int n = static_cast<int>(positions.size());
  std::vector<int> order;
  std::vector<double> key(n);
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    order.push_back(i);
    // A NaN maximum (PSO with v = 0: no preference) orders as -inf, last.
    key[i] = NumpyMax(q[i]);
    if (std::isnan(key[i])) key[i] = -std::numeric_limits<double>::infinity();
  }
  // Ascending stable sort, then reversed: highest first, ties by larger id first.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  std::reverse(order.begin(), order.end());

  std::vector<uint8_t> open(map.water().begin(), map.water().end());
  std::vector<int> actions(n, -1);
  for (int i : order) {
    for (int a = 0; a < kActionCount; ++a) {
      const Cell dest = ActionDestination(positions[i], a, movement_length);
      if (!map.InBounds(dest) || !open[map.index(dest)])
        q[i][a] = -std::numeric_limits<double>::infinity();
    }
    const int chosen = ArgMax(q[i]);
    actions[i] = chosen;
    const Cell dest = ActionDestination(positions[i], chosen, movement_length);
    if (map.InBounds(dest)) open[map.index(dest)] = 0;
  }
  return actions;
}

}  // namespace lakewatch
