// The trained network as a Planner: each active agent's Q values from its own
// observation, the no-go-back mask, then consensus AMask (docs/implementation-notes.md §7). Greedy
// by default; epsilon > 0 replaces, with that probability per fleet step, every Q vector by 8 U(0,
// 1) values (the reference evaluated with epsilon = 0.05). Several networks plan as an ensemble:
// Q(o, a) = mean over the networks, which lowers the variance of the greedy choice between nearly
// equal actions. With symmetries k > 1 each network also reads the observation through the first k
// symmetries g of the grid (grid_symmetry.h):
//   Q(o, a) = (1 / k) sum_g Q(g o, g a)
// an ensemble of one network's views, which the lakes' symmetry makes as valid as o.
// Unless told otherwise, a network plans through the views it was trained through
// (DdqnLearner::trained_views; an ensemble, through its first network's). With
// revisit_steps k > 0 a vehicle's move onto any of the k cells it stood on before its
// current one is a last resort (ApplyRevisitMask): greedy Q values that change little
// from step to step otherwise let a vehicle circle a 4-move loop to the end of its budget.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/cell.h"
#include "core/grid_symmetry.h"
#include "core/rng.h"
#include "planners/planner.h"
#include "rl/ddqn_learner.h"

namespace lakewatch {

class DdqnPlanner : public Planner {
 public:
  DdqnPlanner(std::shared_ptr<DdqnLearner> learner, double epsilon = 0.0)
      : networks_{std::move(learner)}, epsilon_(epsilon) {}
  DdqnPlanner(std::vector<std::shared_ptr<DdqnLearner>> ensemble, double epsilon,
              int symmetries = 1, int revisit_steps = 0)
      : networks_(std::move(ensemble)),
        epsilon_(epsilon),
        symmetries_(symmetries),
        revisit_steps_(revisit_steps) {}
  std::string name() const override { return "ddqn"; }
  void Reset(const Episode& episode) override;
  void AgentJoined(const Episode& episode) override;
  std::vector<int> Act(const Episode& episode) override;
  std::unique_ptr<Planner> Clone() const override { return std::make_unique<DdqnPlanner>(*this); }

 private:
  std::vector<std::shared_ptr<DdqnLearner>> networks_;
  double epsilon_;
  int symmetries_ = 1;
  int revisit_steps_ = 0;
  std::vector<std::vector<Cell>> recent_;  // per agent, its last revisit_steps_ cells
  Rng rng_{0};
};

// Every planner by name: "ddqn" plans with `learner` (shared, read-only; null: "ddqn" is
// refused), the rest come from MakePlanner. The evaluation harness's PlannerMaker.
// `symmetries`: the views it plans through; none: those it was trained through.
std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>
PlannersWithDdqn(std::shared_ptr<DdqnLearner> learner, double epsilon,
                 std::optional<int> symmetries = std::nullopt);

// Whether `network` (loaded from `path`) can plan through `symmetries` views: 1, 4 or 8,
// and 8 only for a map-agnostic network (a map-fixed one cannot read the transposed grid).
Status SymmetriesFit(int symmetries, const DdqnLearner& network, const std::string& path);

// A trained network under its own planner name ("ddqn:LABEL"), so that several can be
// compared in one evaluation. More than one path: an ensemble of those networks.
struct NamedPolicy {
  std::string planner;  // "ddqn:LABEL"
  std::vector<std::string> paths;
};
// Every heuristic by name and each named network (loaded once, shared read-only; a network
// that cannot plan on `map` is refused with its planner name). `symmetries`: 1, 4 or 8
// (DdqnPlanner); 8 transposes the grid, which only a map-agnostic network can read; none:
// each network's trained views.
Result<
    std::function<Result<std::unique_ptr<Planner>>(const std::string&, const EnvironmentConfig&)>>
PlannersWithPolicies(const std::vector<NamedPolicy>& policies, const GridMap& map, double epsilon,
                     std::optional<int> symmetries = std::nullopt);

// (1 / k) sum_g Q(g o, g a) over the k views g of the grid, one row per observation, all
// views in one batch; the identity alone is network.Q. One view g alone is Q(g o, g a): the
// network's values for the lake seen through g, in the real lake's actions.
std::vector<QValues> ViewAveragedQ(DdqnLearner& network,
                                   const std::vector<const Observation*>& observations,
                                   const std::vector<GridSymmetry>& views);
// Over the first k = `symmetries` views (GridSymmetries).
std::vector<QValues> ViewAveragedQ(DdqnLearner& network,
                                   const std::vector<const Observation*>& observations,
                                   int symmetries);

// Q vectors for the active agents (inactive ones get zeros; an ensemble's are the mean of
// its networks', each averaged over `views`), masked with no-go-back and consensus: the
// actions the fleet takes. `random` replaces the Q values by U(0, 1).
std::vector<int> MaskedDdqnActions(const Episode& episode,
                                   const std::vector<DdqnLearner*>& networks, bool random, Rng& rng,
                                   const std::vector<GridSymmetry>& views = {GridSymmetry{}},
                                   const std::vector<std::vector<Cell>>& recent = {});

}  // namespace lakewatch
