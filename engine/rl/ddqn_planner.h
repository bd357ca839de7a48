// The trained network as a Planner: each active agent's Q values from its own
// observation, the no-go-back mask, then consensus AMask (spec §7). Greedy by
// default; epsilon > 0 replaces, with that probability per fleet step, every Q vector
// by 8 U(0, 1) values (the reference evaluated with epsilon = 0.05). Several networks
// plan as an ensemble: Q(o, a) = mean over the networks, which lowers the variance of the
// greedy choice between nearly equal actions.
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
      : networks_{std::move(learner)}, epsilon_(epsilon) {}
  DdqnPlanner(std::vector<std::shared_ptr<DdqnLearner>> ensemble, double epsilon)
      : networks_(std::move(ensemble)), epsilon_(epsilon) {}
  std::string name() const override { return "ddqn"; }
  void Reset(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<DdqnPlanner>(*this); }

 private:
  std::vector<std::shared_ptr<DdqnLearner>> networks_;
  double epsilon_;
  Rng rng_{0};
};

// Every planner by name: "ddqn" plans with `learner` (shared, read-only; null: "ddqn" is
// refused), the rest come from MakePlanner. The evaluation harness's PlannerMaker.
std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>
PlannersWithDdqn(std::shared_ptr<DdqnLearner> learner, double epsilon);

// A trained network under its own planner name ("ddqn:LABEL"), so that several can be
// compared in one evaluation. More than one path: an ensemble of those networks.
struct NamedPolicy {
  std::string planner;  // "ddqn:LABEL"
  std::vector<std::string> paths;
};
// Every heuristic by name and each named network (loaded once, shared read-only; a network
// that cannot plan on `map` is refused with its planner name).
Result<
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>>
PlannersWithPolicies(const std::vector<NamedPolicy>& policies, const GridMap& map, double epsilon);

// Q vectors for the active agents (inactive ones get zeros; an ensemble's are the mean of
// its networks'), masked with no-go-back and consensus: the actions the fleet takes.
// `random` replaces the Q values by U(0, 1).
std::vector<int> MaskedDdqnActions(const Episode& episode,
                                   const std::vector<DdqnLearner*>& networks, bool random,
                                   Rng& rng);

}  // namespace lakewatch
