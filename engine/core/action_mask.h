// Safe actions and the consensus action mask AMask (paper §IV-E; docs/implementation-notes.md §7).
//
// Consensus: "the optimists decide first". Agents are ordered by their maximum
// Q, highest first (ties: larger agent id first, as Python's reversed stable
// sort does). A blocking map starts as the navigation map; each agent in turn
// sets Q = -inf where its destination is blocked, takes the argmax, and blocks
// its chosen destination. If every Q is -inf the argmax is action 0, which may
// then collide. The agents' current cells are not blocked. A destination off the
// grid is blocked (the reference saturates it to the edge, which only differs on
// maps without a land border, where the saturated move would collide anyway).
//
// No-go-back (DRL): before consensus, the Q of the reverse of each agent's
// previous action is set to -1000 (not -inf), so it stays a last resort.
#pragma once

#include <array>
#include <vector>

#include "core/action.h"
#include "core/grid_map.h"

namespace lakewatch {

using QValues = std::array<double, kActionCount>;
using ActionSet = std::array<bool, kActionCount>;

inline constexpr double kNoGoBackQ = -1000.0;
inline constexpr double kRevisitQ = -500.0;

// Actions whose destination is a water cell on the grid.
ActionSet SafeActions(const GridMap& map, const Cell& from, int movement_length);

// numpy's argmax: the first maximum, or the first NaN if any.
int ArgMax(const QValues& q);

// Sets q[(previous + 4) mod 8] = -1000 for agents with a previous action (>= 0).
void ApplyNoGoBack(std::vector<QValues>& q, const std::vector<int>& previous_actions);

// Sets q[a] = kRevisitQ where action a takes agent i onto a cell of recent[i] (the cells
// it stood on before its current one; empty: nothing masked). Applied before no-go-back,
// so the reverse move stays the last resort.
void ApplyRevisitMask(std::vector<QValues>& q, const std::vector<Cell>& positions,
                      const std::vector<std::vector<Cell>>& recent, int movement_length);

// One action per agent; inactive agents (active[i] false) get -1 and block nothing.
// `q` is modified in place as the masking proceeds.
std::vector<int> ConsensusActions(const GridMap& map, const std::vector<Cell>& positions,
                                  const std::vector<bool>& active, std::vector<QValues>& q,
                                  int movement_length);

}  // namespace lakewatch
