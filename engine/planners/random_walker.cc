#include "planners/random_walker.h"

#include "core/action_mask.h"

namespace lakewatch {

void RandomWalker::Reset(const Episode& episode) {
  const int n = static_cast<int>(episode.agents().size());
  if (!carry_ || static_cast<int>(direction_.size()) != n) direction_.assign(n, -1);
  rngs_.clear();
  for (int i = 0; i < n; ++i) {
    const uint64_t sub = shared_seed_ ? 0 : static_cast<uint64_t>(i);
    rngs_.push_back(
        Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kPlanner, sub));
  }
}

void RandomWalker::AgentJoined(const Episode& episode) {
  const size_t i = episode.agents().size() - 1;
  direction_.resize(i + 1, -1);
  const uint64_t sub = shared_seed_ ? 0 : static_cast<uint64_t>(i);
  rngs_.push_back(
      Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kPlanner, sub));
}

int RandomWalker::Decide(const GridMap& map, const Cell& at, int direction, int movement_length,
                         Rng& rng) {
  const ActionSet safe = SafeActions(map, at, movement_length);
  if (direction >= 0 && safe[direction]) return direction;
  std::vector<int> choices;
  for (int a = 0; a < kActionCount; ++a)
    if (safe[a] && (direction < 0 || a != ReverseAction(direction))) choices.push_back(a);
  if (choices.empty() && direction >= 0 && safe[ReverseAction(direction)])
    choices.push_back(ReverseAction(direction));
  if (choices.empty()) return direction >= 0 ? direction : 0;
  return choices[rng.UniformInt(choices.size())];
}

std::vector<int> RandomWalker::Act(const Episode& episode) {
  const std::vector<AgentState>& agents = episode.agents();
  std::vector<int> actions(agents.size(), -1);
  for (size_t i = 0; i < agents.size(); ++i) {
    if (!agents[i].active) continue;
    direction_[i] = Decide(episode.map(), agents[i].position, direction_[i],
                           episode.config().fleet.movement_length, rngs_[i]);
    actions[i] = direction_[i];
  }
  if (episode.config().fleet.full_action_mask) return MaskPreferredActions(episode, actions);
  return actions;
}

}  // namespace lakewatch
