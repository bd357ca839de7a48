#include "planners/planner.h"

namespace lakewatch {

std::vector<int> MaskPreferredActions(const Episode& episode, const std::vector<int>& preferred) {
  const std::vector<AgentState>& fleet = episode.agents();
  const int n = static_cast<int>(fleet.size());
  std::vector<QValues> q(n);
  std::vector<Cell> positions(n);
  std::vector<bool> active(n);
  std::vector<int> previous(n);
  for (int i = 0; i < n; ++i) {
    q[i].fill(0.0);
    if (preferred[i] >= 0) q[i][preferred[i]] = 1.0;
    positions[i] = fleet[i].position;
    active[i] = fleet[i].active;
    previous[i] = fleet[i].last_action;
  }
  ApplyNoGoBack(q, previous);
  return ConsensusActions(episode.map(), positions, active, q,
                          episode.config().fleet.movement_length);
}

}  // namespace lakewatch
