#include "cli/planner_flags.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include "planners/planner_factory.h"
#include "rl/ddqn_planner.h"
#include "rl/policy_library.h"
#include "rl/training_sweep.h"

namespace lakewatch {

void AddPolicyFlags(FlagSet& flags) {
  flags.Add("policy", "PATH",
            "ddqn: network from lakewatch train (default: the bundled ddqn-any-lake, any map)");
  flags.Add("epsilon", "E", "ddqn: probability of a random fleet step (the reference used 0.05)",
            "0");
}

void AddPoliciesFlag(FlagSet& flags) {
  flags.Add("policies", "A,B,...",
            "compare several networks in one table, each as planner ddqn:LABEL (policy files, "
            "or a training sweep's folder for every point's policy)");
}

Result<std::vector<NamedPolicy>> PoliciesFromFlags(const FlagSet& flags) {
  namespace fs = std::filesystem;
  std::vector<std::string> paths;
  std::stringstream list(flags.Get("policies"));
  for (std::string entry; std::getline(list, entry, ',');) {
    if (entry.empty()) continue;
    if (fs::is_directory(entry)) {
      Result<std::vector<std::string>> points = PoliciesInSweepDir(entry);
      if (!points.ok()) return points.status().WithContext("--policies");
      paths.insert(paths.end(), points.value().begin(), points.value().end());
    } else {
      if (!fs::exists(entry)) return Status::Error("--policies: " + entry + ": no such file");
      paths.push_back(entry);
    }
  }
  if (paths.empty()) return Status::Error("--policies: expected policy files or a sweep folder");
  std::vector<NamedPolicy> named;
  for (const std::string& path : paths) {
    const fs::path p(path);
    std::string label =
        p.stem().string() == "policy" ? p.parent_path().filename().string() : p.stem().string();
    std::string planner = "ddqn:" + label;
    for (int k = 2; std::any_of(named.begin(), named.end(),
                                [&](const NamedPolicy& n) { return n.planner == planner; });
         ++k)
      planner = "ddqn:" + label + "#" + std::to_string(k);
    named.push_back({planner, path});
  }
  return named;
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
