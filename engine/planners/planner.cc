#include "planners/planner.h"

namespace lakewatch {

std::vector<int> MaskedActions(const Episode& episode, std::vector<QValues> q, bool no_go_back,
                               const std::vector<std::vector<Cell>>& recent) {
  const std::vector<AgentState>& fleet = episode.agents();
  const int n = static_cast<int>(fleet.size());
  std::vector<Cell> positions(n);
  std::vector<bool> active(n);
  std::vector<int> previous(n);
  for (int i = 0; i < n; ++i) {
    positions[i] = fleet[i].position;
    active[i] = fleet[i].active;
    previous[i] = fleet[i].last_action;
  }
  if (!recent.empty())
    ApplyRevisitMask(q, positions, recent, episode.config().fleet.movement_length);
  if (no_go_back) ApplyNoGoBack(q, previous);
  return ConsensusActions(episode.map(), positions, active, q,
                          episode.config().fleet.movement_length);
}

std::vector<int> MaskPreferredActions(const Episode& episode, const std::vector<int>& preferred) {
  std::vector<QValues> q(preferred.size());
  for (size_t i = 0; i < q.size(); ++i) {
    q[i].fill(0.0);
    if (preferred[i] >= 0) q[i][preferred[i]] = 1.0;
  }
  return MaskedActions(episode, std::move(q), /*no_go_back=*/true);
}

}  // namespace lakewatch
