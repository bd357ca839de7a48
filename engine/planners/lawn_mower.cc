#include "planners/lawn_mower.h"

#include "core/action_mask.h"

namespace lakewatch {

namespace {
int Perpendicular(int a) { return (a + kActionCount - 2) % kActionCount; }
}  // namespace

void LawnMower::Reset(const Episode& episode) {
  // The reference draws int(U(0, 8)) per agent from one generator per episode; here each
  // agent's initial direction comes from the episode's planner stream.
  const int n = static_cast<int>(episode.agents().size());
  Rng rng = Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kPlanner);
  agents_.assign(n, Agent{});
  for (Agent& a : agents_) a.direction = static_cast<int>(rng.UniformInt(kActionCount));
}

void LawnMower::AgentJoined(const Episode& episode) {
  // Its direction from its own planner sub-stream (sub-stream 0 drew the first fleet's).
  const uint64_t sub = episode.agents().size();
  Rng rng = Rng::ForStream(episode.config().seed, episode.episode_index(), Stream::kPlanner, sub);
  agents_.push_back(Agent{});
  agents_.back().direction = static_cast<int>(rng.UniformInt(kActionCount));
}

int LawnMower::Decide(const GridMap& map, const Cell& at, int movement_length, Agent& agent) {
  auto blocked = [&](int action) {
    return !map.IsWater(ActionDestination(at, action, movement_length));
  };
  const int a = agent.direction;
  const int perp = Perpendicular(a), opp = ReverseAction(a);
  switch (agent.state) {
    case State::kForward:
      if (blocked(a)) agent.state = blocked(perp) ? State::kReceed : State::kTurn;
      break;
    case State::kReceed:
      if (!blocked(perp)) agent.state = State::kTurn;
      break;
    case State::kTurn:
      if (agent.turn_count == 1 || blocked(perp)) {
        agent.state = State::kReverse;
        agent.turn_count = 0;
      } else {
        ++agent.turn_count;
      }
      break;
    case State::kReverse:
      if (blocked(opp)) agent.state = blocked(perp) ? State::kReceed2 : State::kTurn2;
      break;
    case State::kReceed2:
      if (!blocked(perp)) agent.state = State::kTurn2;
      break;
    case State::kTurn2:
      if (agent.turn_count == 1 || blocked(perp)) {
        agent.state = State::kForward;
        agent.turn_count = 0;
      } else {
        ++agent.turn_count;
      }
      break;
  }
  int action = a;
  switch (agent.state) {
    case State::kForward:
    case State::kReceed2:
      action = a;
      break;
    case State::kTurn:
    case State::kTurn2:
      action = perp;
      break;
    case State::kReverse:
    case State::kReceed:
      action = opp;
      break;
  }
  if (blocked(action)) {
    agent.direction = perp;
    agent.state = State::kForward;
    action = perp;  // not checked again (docs/implementation-notes.md §10)
  }
  return action;
}

std::vector<int> LawnMower::Act(const Episode& episode) {
  const std::vector<AgentState>& fleet = episode.agents();
  std::vector<int> actions(fleet.size(), -1);
  for (size_t i = 0; i < fleet.size(); ++i) {
    if (!fleet[i].active) continue;
    actions[i] = Decide(episode.map(), fleet[i].position, episode.config().fleet.movement_length,
                        agents_[i]);
  }
  if (episode.config().fleet.full_action_mask) return MaskPreferredActions(episode, actions);
  return actions;
}

}  // namespace lakewatch
