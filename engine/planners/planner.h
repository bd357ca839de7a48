// Planner: everything that chooses the fleet's moves -- the random walker, the
// lawn mower, PSO and the Double DQN -- behind one interface. A planner sees
// the episode read-only: the observation (Episode::Observe), the safe actions
// (Episode::SafeActions) and the fleet (Episode::agents), and returns one
// action per agent.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/episode.h"

namespace lakewatch {

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  // Called after Episode::Reset, before the first Act of an episode.
  virtual void Reset(const Episode& episode) = 0;
  // The episode gained an agent, its last (Episode::AddAgent): make its state, the
  // others' kept as they are.
  virtual void AgentJoined(const Episode& episode) = 0;
  // One action in 0..7 per agent; -1 for agents that are not active.
  virtual std::vector<int> Act(const Episode& episode) = 0;
  // True when Reset keeps state from the previous episode (the reference's heuristics
  // can): such a planner's episodes must run in order, on one instance.
  virtual bool CarriesStateAcrossEpisodes() const { return false; }
  // A planner in the same state, to roll a route forward on a copy of the episode without
  // moving this one's state on.
  virtual std::unique_ptr<Planner> Clone() const = 0;
};

// The fleet's actions from per-agent Q vectors (rows of inactive agents are ignored):
// the revisit mask on each agent's `recent` cells (ApplyRevisitMask; none: off), no-go-back
// on the reverse of each agent's last action when `no_go_back`, then consensus AMask
// (docs/implementation-notes.md §7). Every Q-based planner ends here.
std::vector<int> MaskedActions(const Episode& episode, std::vector<QValues> q, bool no_go_back,
                               const std::vector<std::vector<Cell>>& recent = {});

// Full AMask for a planner that picks one action per agent: its pick scores 1 and the
// other actions 0, then no-go-back and consensus masking (docs/implementation-notes.md §7) keep the
// fleet off land and off each other's destinations. Used when config.fleet.full_action_mask.
std::vector<int> MaskPreferredActions(const Episode& episode, const std::vector<int>& preferred);

}  // namespace lakewatch
