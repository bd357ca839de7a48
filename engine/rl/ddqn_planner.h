// The trained network as a Planner: each active agent's Q values from its own
// observation, the no-go-back mask, then consensus AMask (spec §7). Greedy by
// default; epsilon > 0 replaces, with that probability per fleet step, every Q vector
// by 8 U(0, 1) values (the reference evaluated with epsilon = 0.05).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/rng.h"
#include "planners/planner.h"
#include "rl/ddqn_learner.h"

namespace lakewatch {

class DdqnPlanner : public Planner {
 public:
  DdqnPlanner(std::shared_ptr<DdqnLearner> learner, double epsilon = 0.0)
      : learner_(std::move(learner)), epsilon_(epsilon) {}
  std::string name() const override { return "ddqn"; }
  void Reset(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<DdqnPlanner>(*this); }

 private:
  std::shared_ptr<DdqnLearner> learner_;
  double epsilon_;
  Rng rng_{0};
};

// Every planner by name: "ddqn" plans with `learner` (shared, read-only; null: "ddqn" is
// refused), the rest come from MakePlanner. The evaluation harness's PlannerMaker.
std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>
PlannersWithDdqn(std::shared_ptr<DdqnLearner> learner, double epsilon);

// A trained network under its own planner name ("ddqn:LABEL"), so that several can be
// compared in one evaluation.
struct NamedPolicy {
  std::string planner;  // "ddqn:LABEL"
  std::string path;
};
// Every heuristic by name and each named network (loaded once, shared read-only; a network
// that cannot plan on `map` is refused with its planner name).
Result<
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>>
PlannersWithPolicies(const std::vector<NamedPolicy>& policies, const GridMap& map, double epsilon);

// Q vectors for the active agents (inactive ones get zeros), masked with no-go-back and
// consensus: the actions the fleet takes. `random` replaces the Q values by U(0, 1).
std::vector<int> MaskedDdqnActions(const Episode& episode, DdqnLearner& learner, bool random,
                                   Rng& rng);

}  // namespace lakewatch
