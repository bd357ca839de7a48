// Lawn mower path planner, LMPP (paper §V-D; docs/implementation-notes.md §10). Each agent sweeps
// in lanes: forward along its direction a until blocked, two moves along perp(a) = (a - 2) mod 8,
// back along opp(a) = (a + 4) mod 8 until blocked, two more moves along perp(a), and again. Lanes
// are 2 moves x 2 cells = 4 cells apart.
//
//   state     action     leaves when ("blocked": destination is land or off the grid)
//   FORWARD   a          a blocked: TURN if perp free, else RECEED
//   RECEED    opp(a)     perp free: TURN
//   TURN      perp(a)    after 2 moves or perp blocked: REVERSE
//   REVERSE   opp(a)     opp blocked: TURN2 if perp free, else RECEED2
//   RECEED2   a          perp free: TURN2
//   TURN2     perp(a)    after 2 moves or perp blocked: FORWARD
// Final check: if the chosen move is blocked, a <- perp(a) and the state is FORWARD;
// that new action is not checked again, so it can drive into land (and collide),
// as the reference does. No inter-agent avoidance.
#pragma once

#include "core/rng.h"
#include "planners/planner.h"

namespace lakewatch {

class LawnMower : public Planner {
 public:
  enum class State { kForward, kReceed, kTurn, kReverse, kReceed2, kTurn2 };

  struct Agent {
    int direction = 0;  // a
    State state = State::kForward;
    int turn_count = 0;
  };

  std::string name() const override { return "lawnmower"; }
  void Reset(const Episode& episode) override;
  void AgentJoined(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<LawnMower>(*this); }

  // One agent's decision; updates its state machine.
  static int Decide(const GridMap& map, const Cell& at, int movement_length, Agent& agent);

  const std::vector<Agent>& agents() const { return agents_; }

 private:
  std::vector<Agent> agents_;
};

}  // namespace lakewatch
