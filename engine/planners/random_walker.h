// Random walker path planner, RWPP (paper §V-D; docs/implementation-notes.md §10). Each agent keeps
// its direction while the cell two moves ahead is water on the grid; when blocked it draws
// uniformly among the actions whose destination is water, except the reverse of its direction. Its
// first action is drawn the same way with no exclusion. No inter-agent avoidance.
//
// Each episode's draws come from its own stream. The reference keeps the walker's
// direction across episodes: config.planners.random_walker_carry_direction does too.
// Where only the reverse is free it goes back; where no move is free it keeps its
// direction (and collides), where the reference would fail.
// config.planners.random_walker_shared_seed: every agent's generator starts from the
// same seed (paper era) instead of one per agent (HEAD).
#pragma once

#include "core/rng.h"
#include "planners/planner.h"

namespace lakewatch {

class RandomWalker : public Planner {
 public:
  RandomWalker() = default;
  explicit RandomWalker(const PlannerConfig& config)
      : shared_seed_(config.random_walker_shared_seed),
        carry_(config.random_walker_carry_direction) {}
  std::string name() const override { return "random"; }
  void Reset(const Episode& episode) override;
  void AgentJoined(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<RandomWalker>(*this); }
  bool CarriesStateAcrossEpisodes() const override { return carry_; }

  // One agent's decision from its cell and current direction (-1: none yet).
  static int Decide(const GridMap& map, const Cell& at, int direction, int movement_length,
                    Rng& rng);

 private:
  bool shared_seed_ = false;
  bool carry_ = false;
  std::vector<int> direction_;
  std::vector<Rng> rngs_;
};

}  // namespace lakewatch
