#include "cli/planner_flags.h"

#include <memory>

#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"

namespace lakewatch {

void AddPolicyFlags(FlagSet& flags) {
  flags.Add("policy", "PATH",
            "ddqn: network from lakewatch train (default: the bundled ddqn-any-lake, any map)");
  flags.Add("epsilon", "E", "ddqn: probability of a random fleet step (the reference used 0.05)",
            "0");
}

Result<PlannerMaker> PlannerMakerFromFlags(const FlagSet& flags, const GridMap& map,
                                           bool needs_ddqn) {
  std::shared_ptr<DdqnLearner> learner;
  double epsilon = 0.0;
  if (needs_ddqn) {
    std::string path = flags.Get("policy");
    if (!flags.Has("policy")) {
      Result<std::string> bundled = BundledPolicyPath();
      if (!bundled.ok()) return Status::Error("planner ddqn: " + bundled.message());
      path = bundled.value();
    }
    Result<std::unique_ptr<DdqnLearner>> loaded = DdqnLearner::FromPolicyFile(path, map);
    if (!loaded.ok()) return loaded.status();
    ConfigureTorchForCpu();
    learner = std::shared_ptr<DdqnLearner>(loaded.take());
    Result<double> e = flags.GetDouble("epsilon", 0.0, 1.0);
    if (!e.ok()) return e.status();
    epsilon = e.value();
  }
  return PlannerMaker(PlannersWithDdqn(learner, epsilon));
}

}  // namespace lakewatch
